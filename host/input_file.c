/* Regular files only for the host tools' whole-file inputs (input_file.h): stat before
 * the open, since opening a FIFO for reading already blocks until a writer comes, and
 * fstat after it, for a file replaced in between. */
#include "input_file.h"

#include <errno.h>
#include <string.h>
#include <sys/stat.h>

#include "err_msg.h"

static const char *kind(mode_t m)
{
    if (S_ISDIR(m)) return "a directory";
    if (S_ISFIFO(m)) return "a FIFO or pipe";
    if (S_ISCHR(m) || S_ISBLK(m)) return "a device";
    if (S_ISSOCK(m)) return "a socket";
    return "another kind";
}

int input_file_check(const char *path, char *err, size_t errlen)
{
    struct stat st;
    if (path == NULL) {
        host_msg(err, errlen, "no file name (NULL)");
        return -1;
    }
    if (stat(path, &st) != 0) {
        host_msg(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    if (!S_ISREG(st.st_mode)) {
        host_msg(err, errlen, "%s: not a regular file (%s)", path, kind(st.st_mode));
        return -1;
    }
    return 0;
}

FILE *input_file_open(const char *path, const char *mode, char *err, size_t errlen)
{
    struct stat st;
    FILE *fp;
    if (input_file_check(path, err, errlen) != 0) return NULL;
    fp = fopen(path, mode);
    if (fp == NULL) {
        host_msg(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return NULL;
    }
    if (fstat(fileno(fp), &st) != 0 || !S_ISREG(st.st_mode)) {
        host_msg(err, errlen, "%s: not a regular file (it changed while being opened)", path);
        (void)fclose(fp);
        return NULL;
    }
    return fp;
}

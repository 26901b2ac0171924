/* Whole-file inputs are regular files only (host/input_file.h): a FIFO, a pipe through
 * /proc/self/fd, a directory or a device named as a scenario, a parameters file, a URDF,
 * a mesh or a height field is refused at once with a message saying what it is, and
 * never read (a FIFO without a writer would block the reader for ever); a URDF over its
 * size bound is refused, not read into memory without end. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "hpfc/params.h"
#include "input_file.h"
#include "params_file.h"
#include "scenario.h"
#include "urdf.h"

static char dir[256], fifo[300], reg[300], big[300], ini[300], missing[300];
static char err[600];

static int setup(void **st)
{
    const char *base = getenv("TMPDIR");
    FILE *f;
    (void)st;
    snprintf(dir, sizeof dir, "%s/hpfc_input.XXXXXX", base && *base ? base : "/tmp");
    if (!mkdtemp(dir)) return -1;
    snprintf(fifo, sizeof fifo, "%s/fifo", dir);
    snprintf(reg, sizeof reg, "%s/plain.txt", dir);
    snprintf(big, sizeof big, "%s/big.urdf", dir);
    snprintf(ini, sizeof ini, "%s/s.ini", dir);
    snprintf(missing, sizeof missing, "%s/no-such-file", dir);
    if (mkfifo(fifo, 0600) != 0) return -1;
    f = fopen(reg, "w");
    if (!f) return -1;
    fputs("x\n", f);
    fclose(f);
    /* sparse: HPFC_URDF_FILE_MAX + 1 bytes of zeros, one block on disk */
    f = fopen(big, "w");
    if (!f || ftruncate(fileno(f), (off_t)HPFC_URDF_FILE_MAX + 1) != 0) return -1;
    fclose(f);
    return 0;
}

static int teardown(void **st)
{
    (void)st;
    remove(fifo);
    remove(reg);
    remove(big);
    remove(ini);
    rmdir(dir);
    return 0;
}

static void says(const char *path, const char *what)
{
    char want[400];
    snprintf(want, sizeof want, "%s: %s", path, what);
    if (strstr(err, want) == NULL) print_message("got: %s\nwant: %s\n", err, want);
    assert_non_null(strstr(err, want));
}

static void test_kinds(void **st)
{
    int p[2];
    char via[64];
    FILE *f;
    (void)st;
    assert_int_equal(input_file_check(reg, err, sizeof err), 0);
    f = input_file_open(reg, "r", err, sizeof err);
    assert_non_null(f);
    assert_int_equal(fgetc(f), 'x');
    fclose(f);

    assert_null(input_file_open(fifo, "r", err, sizeof err)); /* returns: never opened */
    says(fifo, "not a regular file (a FIFO or pipe)");
    assert_int_equal(input_file_check(dir, err, sizeof err), -1);
    says(dir, "not a regular file (a directory)");
    assert_null(input_file_open("/dev/zero", "rb", err, sizeof err));
    says("/dev/zero", "not a regular file (a device)");
    assert_int_equal(input_file_check(missing, err, sizeof err), -1);
    says(missing, "cannot open: No such file or directory");
    assert_int_equal(input_file_check(NULL, err, sizeof err), -1);
    assert_int_equal(input_file_check(NULL, NULL, 0), -1);

    /* a pipe of the process itself, named through /proc (what a fuzzer's relative name
     * beside /proc/self/fd/N reaches) */
    assert_int_equal(pipe(p), 0);
    snprintf(via, sizeof via, "/proc/self/fd/%d", p[0]);
    assert_null(input_file_open(via, "r", err, sizeof err));
    says(via, "not a regular file (a FIFO or pipe)");
    close(p[0]);
    close(p[1]);
}

/* Each reader of a whole file refuses the FIFO with its path in the message. */
static void test_readers(void **st)
{
    hpfc_params prm;
    hpfc_urdf_arm arm;
    sim_scenario sc;
    FILE *f;
    (void)st;
    assert_int_equal(sim_scenario_default(&sc, err, sizeof err), 0);
    assert_int_equal(sim_scenario_load(&sc, fifo, err, sizeof err), -1);
    says(fifo, "not a regular file");

    hpfc_params_default(&prm);
    assert_int_not_equal(hpfc_params_file_load(fifo, &prm, 1, err, sizeof err), 0);
    says(fifo, "not a regular file");

    assert_int_equal(hpfc_urdf_load(fifo, NULL, NULL, &arm, err, sizeof err), -1);
    says(fifo, "not a regular file");
    assert_int_equal(hpfc_urdf_load(big, NULL, NULL, &arm, err, sizeof err), -1);
    says(big, "larger than 16 MiB, not read");

    /* a part's file named in a scenario, relative: beside the scenario file */
    {
        static const char *shapes[] = {"heightfield", "mesh"};
        int i;
        for (i = 0; i < 2; ++i) {
            assert_int_equal(sim_scenario_default(&sc, err, sizeof err), 0);
            f = fopen(ini, "w");
            assert_non_null(f);
            fprintf(f, "[target]\nshape = %s\nfile = fifo\n", shapes[i]);
            fclose(f);
            assert_int_equal(sim_scenario_load(&sc, ini, err, sizeof err), -1);
            says(fifo, "not a regular file (a FIFO or pipe)");
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_kinds),
        cmocka_unit_test(test_readers),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}

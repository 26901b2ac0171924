/* Opening a file that the host tools read whole before anything runs (a scenario, a
 * parameters file, a URDF, a part's mesh or height field): only a regular file is
 * taken. A FIFO, a terminal or a device named there (a slip of the hand, or /dev/fd/N,
 * /dev/zero) would block the program or feed it without end; it is refused with a
 * message instead. Streams (hpfc-replay's input, "-") are not opened through this. */
#ifndef HPFC_HOST_INPUT_FILE_H
#define HPFC_HOST_INPUT_FILE_H

#include <stddef.h>
#include <stdio.h>

/** 0 when path names a regular file (after symbolic links); else -1 and err says
 *  "PATH: cannot open: REASON" (it does not exist, ...) or "PATH: not a regular file
 *  (a directory | a FIFO or pipe | a device | a socket)". For readers that open by
 *  name themselves (ADMesh); nothing is opened. */
int input_file_check(const char *path, char *err, size_t errlen);

/** path opened with mode ("r" or "rb") after input_file_check, and checked again on
 *  the open stream (the file may have been replaced in between); NULL and err as
 *  above otherwise. */
FILE *input_file_open(const char *path, const char *mode, char *err, size_t errlen);

#endif

/* How the host readers answer a refusal: a one-line message formatted into the caller's
 * buffer, which may be NULL when its size is 0 (then nothing is written). One home for
 * what every reader of a file, a URDF or a command line does with its err argument. */
#ifndef HPFC_HOST_ERR_MSG_H
#define HPFC_HOST_ERR_MSG_H

#include <stddef.h>

#if defined(__GNUC__)
#define HOST_PRINTF(f, a) __attribute__((format(printf, f, a)))
#else
#define HOST_PRINTF(f, a)
#endif

/** vsnprintf into err (errlen bytes) unless err is NULL or errlen 0 */
void host_msg(char *err, size_t errlen, const char *fmt, ...) HOST_PRINTF(3, 4);

/** host_msg, then -1: `return host_fail(err, errlen, "...", ...);` */
int host_fail(char *err, size_t errlen, const char *fmt, ...) HOST_PRINTF(3, 4);

#endif

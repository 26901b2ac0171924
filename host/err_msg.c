/* The host readers' refusal messages (err_msg.h). */
#include "err_msg.h"

#include <stdarg.h>
#include <stdio.h>

static void vmsg(char *err, size_t errlen, const char *fmt, va_list ap)
{
    if (err != NULL && errlen > 0) (void)vsnprintf(err, errlen, fmt, ap);
}

void host_msg(char *err, size_t errlen, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vmsg(err, errlen, fmt, ap);
    va_end(ap);
}

int host_fail(char *err, size_t errlen, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vmsg(err, errlen, fmt, ap);
    va_end(ap);
    return -1;
}

/* Shared pieces of every port: result names and the monotonic clock. */
#include "port.h"

#include <time.h>

const char *hpfc_port_result_str(int r)
{
    switch (r) {
    case HPFC_PORT_OK: return "ok";
    case HPFC_PORT_NO_DATA: return "no new data";
    case HPFC_PORT_E_ARG: return "bad argument or configuration";
    case HPFC_PORT_E_IO: return "operating-system I/O error";
    case HPFC_PORT_E_PROTO: return "malformed or unexpected message";
    case HPFC_PORT_E_TIMEOUT: return "timeout";
    case HPFC_PORT_E_DEVICE: return "device reports a fault";
    case HPFC_PORT_E_STATE: return "wrong state for this call";
    default: return "unknown port result";
    }
}

uint64_t hpfc_port_clock_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

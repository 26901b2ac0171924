/* UDP sockets on 127.0.0.1 for the loopback tests of tests/port/: what another process
 * on the host holds (a stranger, an intruder, a sensor that never answers). Test
 * support only. */
#ifndef HPFC_TEST_LOOPBACK_H
#define HPFC_TEST_LOOPBACK_H

#include <stdint.h>

/** A non-blocking UDP socket bound to 127.0.0.1 on a free port; -1 on failure. */
int loopback_udp(void);
/** The port fd is bound to (host order); 0 on failure. */
uint16_t loopback_port(int fd);

#endif

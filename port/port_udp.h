/* The udp port: joints over the HPJ protocol and the force/torque sensor over ATI's
 * RDT, both on UDP, behind the port contract. */
#ifndef HPFC_PORT_UDP_H
#define HPFC_PORT_UDP_H

#include "jproto_client.h"
#include "port.h"
#include "rdt_client.h"

typedef struct {
    hpfc_rdt_client_config sensor;     /**< sensor address and counts per unit required */
    hpfc_jproto_client_config joints;  /**< robot address and n required */
} hpfc_port_udp_cfg;

typedef struct {
    hpfc_rdt_client rdt;
    hpfc_jproto_client jp;
    int open;
} hpfc_port_udp;

/** Fills both halves' defaults (ports 49152 and 49200); addresses, n and scale unset. */
void hpfc_port_udp_config_default(hpfc_port_udp_cfg *cfg);

/** Opens both sockets, starts the sensor stream (start retries of the RDT config) and
 *  introduces the controller to the robot side. clock NULL: the monotonic clock.
 *  HPFC_PORT_OK; E_ARG, E_IO, E_TIMEOUT (the sensor never answered) with p->err. */
int hpfc_port_udp_open(hpfc_port *p, hpfc_port_udp *u, const hpfc_port_udp_cfg *cfg,
                       uint64_t (*clock)(void));

#endif

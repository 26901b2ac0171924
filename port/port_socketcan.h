/* The socketcan port: CiA 402 drives on a CAN bus (SocketCAN, or any can_io seam) for
 * the joints, and optionally an ATI RDT sensor on UDP, behind the port contract. The
 * master clocks the bus: each command ends the period with the RPDOs and one SYNC. */
#ifndef HPFC_PORT_SOCKETCAN_H
#define HPFC_PORT_SOCKETCAN_H

#include "can_io.h"
#include "cia402.h"
#include "port.h"
#include "rdt_client.h"

typedef struct {
    const char *ifname;               /**< "can0", "vcan0"; NULL: the caller passes an io */
    hpfc_cia402_group_cfg drives;     /**< one drive per joint, node ids, units, timeouts */
    uint64_t poll_timeout_ns;         /**< wait for the TPDOs answering a SYNC (2 ms) */
    int use_sensor;                   /**< 1: the wrench comes from an RDT sensor */
    hpfc_rdt_client_config sensor;
} hpfc_port_socketcan_cfg;

typedef struct {
    hpfc_can_io own_io;
    hpfc_can_io *io;
    hpfc_cia402_group g;
    hpfc_rdt_client rdt;
    hpfc_port_socketcan_cfg cfg;
    uint32_t last_seq;                /**< SYNC count of the last state returned */
    int has_sensor, open, enabling;
    uint64_t enable_t0;
} hpfc_port_socketcan;

/** Defaults: n drives at nodes 1..n, mode 9, 2 ms poll, no sensor. */
void hpfc_port_socketcan_config_default(hpfc_port_socketcan_cfg *cfg, int n);

/** Opens the bus (ifname, or io when ifname is NULL) and the sensor. Does not enable the
 *  drives: see hpfc_port_socketcan_enable. clock NULL: the monotonic clock. */
int hpfc_port_socketcan_open(hpfc_port *p, hpfc_port_socketcan *s,
                             const hpfc_port_socketcan_cfg *cfg, hpfc_can_io *io,
                             uint64_t (*clock)(void));

/** One period of the enable phase at now_ns (NMT start, fault reset, enable sequence:
 *  the frames, one SYNC, then a poll). HPFC_PORT_OK once every drive is in operation
 *  enabled, HPFC_PORT_NO_DATA while in progress, HPFC_PORT_E_DEVICE (a drive faulted or
 *  timed out: p->err names it) or HPFC_PORT_E_IO. */
int hpfc_port_socketcan_enable_cycle(hpfc_port *p, uint64_t now_ns);

/** The enable phase with real drives: enable cycles every period_ns until enabled or
 *  timeout_ns. */
int hpfc_port_socketcan_enable(hpfc_port *p, uint64_t period_ns, uint64_t timeout_ns);

#endif

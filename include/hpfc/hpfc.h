/* hpfc: hybrid position-force control by sliding modes and task priority, for robotic
 * surface polishing (Solanes et al., ASME J. Manuf. Sci. Eng. 141(1), 2019).
 * Include this one header for the whole public API. */
#ifndef HPFC_H
#define HPFC_H

#include "hpfc/config.h"
#include "hpfc/status.h"
#include "hpfc/mat.h"
#include "hpfc/svd.h"
#include "hpfc/pose.h"
#include "hpfc/kin.h"
#include "hpfc/robots.h"
#include "hpfc/params.h"
#include "hpfc/wrench.h"
#include "hpfc/payload.h"
#include "hpfc/priority.h"
#include "hpfc/contact.h"
#include "hpfc/joint_limits.h"
#include "hpfc/controller.h"
#include "hpfc/chatter.h"
#include "hpfc/supervisor.h"

#define HPFC_VERSION_MAJOR 0
#define HPFC_VERSION_MINOR 1
#define HPFC_VERSION_PATCH 0

#endif

/* URDF reader of the host layer (docs/urdf.md): a robot description file -> the
 * hpfc_chain of one serial chain of it, with what the simulated plants and the guard
 * need besides: joint position, velocity and effort limits, joint and link names, the
 * inertial of every moving link, the flange. Not part of the core (which never parses,
 * allocates or does I/O): it links expat, allocates while it parses and frees it all
 * before it returns. It never prints and never aborts; every refusal is one message.
 *
 * What it takes from the file:
 * - The chain runs from a base link to a tip link, both named by the caller or, for a
 *   NULL name, chosen: the base is the root link of the tree; the tip is the deepest
 *   leaf below the base, the one with the most revolute and continuous joints on its
 *   way, where a prismatic, planar, floating or mimic joint ends a way (such a joint
 *   can never be in a chain); of leaves that tie, the first <link> in the file. A note
 *   says which it took.
 * - Joints of the chain: revolute and continuous (moving), fixed (folded). Refused in
 *   the chain: prismatic, planar, floating, mimic joints; more than HPFC_MAX_DOF moving
 *   joints; none. Joints off the chain (a head pan, fingers, a camera mount) are
 *   ignored, of any type, and a note names them.
 * - Fixed joints are folded: the ones between two moving joints into the next one's
 *   origin (its xyz/rpy are then those of the product, taken apart again so that
 *   Rz(yaw) Ry(pitch) Rx(roll) gives the product back to round-off also near pitch
 *   +-pi/2); the ones before the first moving joint into chain.base (the base link ->
 *   the first moving joint's parent; identity when there are none); the ones after the
 *   last moving joint into chain.flange (last joint frame -> the tip link's frame: the
 *   flange is the tip link's frame). chain.sensor and chain.tcp are the identity: the
 *   programs set the tool (hpfc_chain_set_tool).
 * - Inertials: every link attached to a moving link through fixed joints only (on the
 *   chain or on a fixed branch off it) is lumped into that moving link: masses summed,
 *   the COM their mass-weighted mean, the inertia about that COM by the parallel-axis
 *   theorem, all in the moving link's frame (rpy 0). A moving link with nothing to lump
 *   keeps its <inertial> exactly as written. Links past a moving joint off the chain
 *   (the head on its pan joint, fingers) are in no inertial.
 * - Limits: revolute joints need <limit> (URDF); lower and upper default to 0 (URDF)
 *   and must give lower < upper. Continuous joints get lower = -2 pi, upper = 2 pi
 *   (HPFC_URDF_CONTINUOUS_LIMIT): finite as kin.c needs, a whole turn to either side of
 *   0, so that every angle has a representative in [-pi, pi], at least pi - jl_margin
 *   from both soft limits (docs/urdf.md). velocity must be > 0 (the core's vel_max; the
 *   URDF requires the attribute too). effort 0 or missing: effort_max 0, "unknown"
 *   (kin.h), said in a note; a negative effort is refused. The acceleration attribute
 *   some makers add to <limit> (Franka; not URDF) is acc_max when present, else 0.
 * - Numbers: strtod on each whitespace-separated token, the whole token, decimal only
 *   (no hex, inf, nan); NaN or Inf (an overflow) and a wrong count are refused. Axes
 *   default to 1 0 0 (URDF), are normalised, and a zero axis on a moving joint is
 *   refused. Every number the reader reads (joint origins, axes, limits; inertials) is
 *   checked wherever it is, on the chain or not.
 * - Skipped unread: <visual>, <collision>, <material>, <transmission>, <gazebo>, any
 *   element or attribute with a namespace prefix (drake:...), and anything else the
 *   reader does not know; mesh files (package://...) are never opened. A xacro:
 *   element is refused (expand the file with xacro first).
 * Refused besides: malformed XML (expat's message and line), a root element other than
 *   <robot>, a joint whose parent or child link does not exist, a link defined twice
 *   or with two parent joints, a loop, a second root link, a named base or tip that
 *   does not exist, a tip not below the base, a name longer than HPFC_URDF_NAME_MAX - 1
 *   bytes on the chain. Messages name the joint or link and the line. */
#ifndef HPFC_HOST_URDF_H
#define HPFC_HOST_URDF_H

#include <stddef.h>

#include "hpfc/kin.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Longest name of a chain link or joint, with its terminator. */
#define HPFC_URDF_NAME_MAX 128
/** Notes of one read, and the length of each, with its terminator. */
#define HPFC_URDF_NOTES 8
#define HPFC_URDF_NOTE_LEN 320
/** The position limits of a continuous joint: -2 pi .. 2 pi. */
#define HPFC_URDF_CONTINUOUS_LIMIT 6.283185307179586

/** A link's inertial as URDF writes it: mass, the COM frame's origin in the link frame
 *  (xyz, rpy) and the inertia about the COM in that frame. */
typedef struct {
    double mass;                       /**< kg, >= 0; 0 and all zero: no <inertial> */
    double xyz[3];                     /**< COM in the link frame, m */
    double rpy[3];                     /**< axes of the inertia below in the link frame */
    double ixx, ixy, ixz, iyy, iyz, izz; /**< kg m^2 about the COM */
} hpfc_urdf_inertial;

/** Per joint flags (hpfc_urdf_arm.flags). */
enum {
    HPFC_URDF_CONTINUOUS = 1,          /**< a continuous joint: limits +-2 pi, not read */
    HPFC_URDF_EFFORT_UNKNOWN = 2,      /**< effort 0 or missing: effort_max 0 */
    HPFC_URDF_FOLDED = 4,              /**< fixed joints folded into this origin */
    HPFC_URDF_LUMPED = 8               /**< links lumped into this joint's link */
};

/** One serial chain read from a URDF. chain is initialised (hpfc_chain_init): joint i is
 *  the i-th moving joint from the base; its child link is link_name[i], whose inertial
 *  (with the lumped links) is inertial[i], in the frame of joint i (the link frame). */
typedef struct {
    hpfc_chain chain;
    char robot_name[HPFC_URDF_NAME_MAX];           /**< <robot name>, cut to fit */
    char joint_name[HPFC_MAX_DOF][HPFC_URDF_NAME_MAX];
    char link_name[HPFC_MAX_DOF][HPFC_URDF_NAME_MAX];
    long joint_line[HPFC_MAX_DOF];                 /**< line of each joint's <joint> */
    unsigned flags[HPFC_MAX_DOF];                  /**< HPFC_URDF_* */
    hpfc_urdf_inertial inertial[HPFC_MAX_DOF];
    char base[HPFC_URDF_NAME_MAX];                 /**< the base link */
    char tip[HPFC_URDF_NAME_MAX];                  /**< the tip link: the flange frame */
    int nnotes;
    /** What the reader chose or left out, one sentence each, for the program to print
     *  (the default chain, branches ignored, continuous joints, unknown efforts, links
     *  lumped). When there are more, the last says how many were left out. */
    char note[HPFC_URDF_NOTES][HPFC_URDF_NOTE_LEN];
} hpfc_urdf_arm;

/** Reads the URDF in xml[0..len) (not NUL-terminated; any bytes). base and tip name the
 *  chain's end links, or are NULL (the root link; the deepest leaf below the base).
 *  Returns 0 and fills *arm, or -1 with a one-line message in err (errlen bytes; err
 *  may be NULL when errlen is 0), "line N: ..." where a line is known; *arm is then
 *  zeroed. */
int hpfc_urdf_parse(const char *xml, size_t len, const char *base, const char *tip,
                    hpfc_urdf_arm *arm, char *err, size_t errlen);

/** Largest URDF file hpfc_urdf_load reads (bytes). Vendors' files are tens of kB; the
 *  meshes they name are not read. */
#define HPFC_URDF_FILE_MAX (16u << 20)

/** Reads the file at path with hpfc_urdf_parse; messages start with "PATH: ". Only a
 *  regular file of at most HPFC_URDF_FILE_MAX bytes (host/input_file.h). */
int hpfc_urdf_load(const char *path, const char *base, const char *tip, hpfc_urdf_arm *arm,
                   char *err, size_t errlen);

/** URDF angles of a rotation R: rpy with Rz(yaw) Ry(pitch) Rx(roll) = R to round-off,
 *  also near pitch +-pi/2 (roll takes up yaw's error there). What the reader writes into
 *  an origin that fixed joints were folded into, and the writer (urdf_write.h) starts
 *  from for the base and the flange. */
void hpfc_urdf_rpy_of(const double R[3][3], double rpy[3]);

#ifdef __cplusplus
}
#endif

#endif

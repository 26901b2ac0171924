/* Input sets for timing hpfc_step: a recorded E1-like toy-plant run and the adversarial
 * classes (singular, near-singular, all constraints active, switching, NaN, ten modes),
 * shared by the WCET tool (C) and the Eigen bench (C++) so both see the same inputs. */
#ifndef HPFC_SIM_TIMING_STATES_H
#define HPFC_SIM_TIMING_STATES_H

#include "hpfc/hpfc.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Status every step of a class must return, or mixed. */
#define TIMING_EXPECT_MIXED (-1)

/** One set of inputs with the controller configuration it is run with. */
typedef struct {
    char name[32];
    char what[112];            /**< one-line description for the reports */
    int panda;                 /**< 0: Sawyer, 1: Panda */
    hpfc_params p;
    int count;
    hpfc_input *in;            /**< count inputs (malloc'd, host tool memory) */
    int expect;                /**< hpfc_status of every step, or TIMING_EXPECT_MIXED */
    int typical;               /**< 1 for the recorded in-contact run: the ratio base */
    int tight;                 /**< 1: the chain gets the joint limits below */
    double lower[HPFC_MAX_DOF], upper[HPFC_MAX_DOF];
} timing_class;

/** Runs the E1-like closed loop (Sawyer, toy plant, circle, wall, Nano25-class sensor
 *  noise, default parameters) for steps periods and writes every hpfc_input to path.
 *  Returns 0, or -1 with a message on stderr. */
int timing_record(const char *path, int steps);

/** Reads a file written by timing_record (same build: raw structs). *in is malloc'd. */
int timing_load(const char *path, hpfc_input **in, int *count);

/** Builds every class (only the one named only, if not NULL) from the recorded run
 *  (copied, not referenced). Returns the number of classes (<= max), or -1.
 *  Deterministic: same run, same classes, whether built alone or all together. */
int timing_classes(const hpfc_input *run, int nrun, timing_class *cls, int max,
                 const char *only);

void timing_classes_free(timing_class *cls, int n);

/** Index of the class called name, or -1. */
int timing_find(const timing_class *cls, int n, const char *name);

/** The arm of class c: its robot, with the class's joint limits when it has its own. */
hpfc_status timing_chain(const timing_class *c, hpfc_chain *ch);

/** A fresh controller for class c (its robot and parameters). */
hpfc_status timing_ctrl_init(const timing_class *c, hpfc_ctrl *ctrl);

#ifdef __cplusplus
}
#endif

#endif

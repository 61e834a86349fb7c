/* Where a saloon-door FMU's substep spends its time: built against the FMU's own C sources (its
 * model file is included, so that its static functions can be timed one by one), it drives the
 * openers (ip, sp, ad, gh of both sides, as benchmarks/fmu.py does) for 0.3 s from ICP, and then
 * times at that state, each over REPEATS calls (CPU time):
 *
 *   configure   what depends on the coordinates only (the pose and its derivatives, the points,
 *               the muscle lines, the mass matrix)
 *   motion      the accelerations at a configured state (the muscle forces, the velocity products)
 *   evaluate    the integrator's evaluation: one configure and one motion at the state, and the
 *               Jacobian by forward differences (a motion per speed, a configure and a motion per
 *               coordinate)
 *   substep     one substep of doStep(0, 10) at internal_step 1 ms (10,000 substeps)
 *
 * and prints one line each: name, microseconds per call.
 *
 * usage: saloon_costs REPEATS
 * build: gcc -std=c99 -O3 -I SOURCES saloon_costs.c SOURCES/jaw_constants.c -lm (SOURCES: the FMU's sources/) */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "jaw_saloon.c"

static const char *const OPENERS[] = {"ip", "sp", "ad", "gh"};

static double cpu_seconds(void)
{
    struct timespec now;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &now);
    return (double)now.tv_sec + 1e-9 * (double)now.tv_nsec;
}

static int is_opener(const char *name)
{
    size_t k;
    for (k = 0; k < sizeof(OPENERS) / sizeof(OPENERS[0]); k++) {
        if (strcmp(name + 1, OPENERS[k]) == 0) return 1;  /* names are side + muscle: lip, rip, ... */
    }
    return 0;
}

static void start(jm_model *model)
{
    int i;
    jm_model_reset(model);
    model->state.parameters.internal_step = 1e-3;
    model->state.parameters.max_substeps = 1e6;
    jm_model_derive(model);
    for (i = 0; i < JM_MUSCLE_COUNT; i++) model->state.excitation[i] = is_opener(JM_DATA.muscle[i].name) ? 1.0 : 0.0;
}

int main(int argc, char **argv)
{
    static jm_model model;
    static jm_evaluation ev;
    static jm_configuration at;
    long repeats = argc > 1 ? atol(argv[1]) : 100000, r;
    double began, q[JM_N], qd[JM_N];
    start(&model);
    if (jm_model_advance(&model, 0.0, 0.3) != JM_ADVANCED) return 1;
    memcpy(q, model.state.q, sizeof(q));
    memcpy(qd, model.state.qd, sizeof(qd));
    began = cpu_seconds();
    for (r = 0; r < repeats; r++) configure(&model.constants, q, &at);
    printf("configure %.4f\n", (cpu_seconds() - began) / (double)repeats * 1e6);
    began = cpu_seconds();
    for (r = 0; r < repeats; r++) motion(&model.constants, &model.state, &at, q, qd, model.state.activation, &ev);
    printf("motion %.4f\n", (cpu_seconds() - began) / (double)repeats * 1e6);
    began = cpu_seconds();
    for (r = 0; r < repeats / 10; r++) evaluate(&model.constants, &model.state, q, qd, model.state.activation, &ev);
    printf("evaluate %.4f\n", (cpu_seconds() - began) / (double)(repeats / 10) * 1e6);
    start(&model);
    began = cpu_seconds();
    if (jm_model_advance(&model, 0.0, 10.0) != JM_ADVANCED) return 1;
    printf("substep %.4f\n", (cpu_seconds() - began) / 1e4 * 1e6);
    return 0;
}

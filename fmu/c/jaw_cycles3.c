/* FMI 3 instantiate/step/state/free cycles without Python, for leak checks.
 *
 * usage: jaw_cycles3 LIBRARY TOKEN CYCLES */
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include "fmi3Functions.h"

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message)
{
    (void)env;
    fprintf(stderr, "[%d %s] %s\n", (int)status, category, message);
}

int main(int argc, char **argv)
{
    fmi3InstantiateCoSimulationTYPE *instantiate;
    fmi3FreeInstanceTYPE *free_instance;
    fmi3EnterInitializationModeTYPE *enter;
    fmi3ExitInitializationModeTYPE *exit_init;
    fmi3DoStepTYPE *do_step;
    fmi3GetFMUStateTYPE *get_state;
    fmi3FreeFMUStateTYPE *free_state;
    void *library;
    int cycles, k;
    if (argc < 4) return 2;
    cycles = atoi(argv[3]);
    library = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!library) return 1;
    instantiate = (fmi3InstantiateCoSimulationTYPE *)dlsym(library, "fmi3InstantiateCoSimulation");
    free_instance = (fmi3FreeInstanceTYPE *)dlsym(library, "fmi3FreeInstance");
    enter = (fmi3EnterInitializationModeTYPE *)dlsym(library, "fmi3EnterInitializationMode");
    exit_init = (fmi3ExitInitializationModeTYPE *)dlsym(library, "fmi3ExitInitializationMode");
    do_step = (fmi3DoStepTYPE *)dlsym(library, "fmi3DoStep");
    get_state = (fmi3GetFMUStateTYPE *)dlsym(library, "fmi3GetFMUState");
    free_state = (fmi3FreeFMUStateTYPE *)dlsym(library, "fmi3FreeFMUState");
    if (!instantiate || !free_instance || !enter || !exit_init || !do_step || !get_state || !free_state) return 1;
    for (k = 0; k < cycles; k++) {
        fmi3Boolean event, terminate, early;
        fmi3Float64 last;
        fmi3FMUState state = NULL;
        fmi3Instance c = instantiate("cycle", argv[2], "", fmi3False, fmi3False, fmi3False, fmi3False, NULL, 0,
                                     NULL, logger, NULL);
        if (!c) return 1;
        if (enter(c, fmi3False, 0.0, 0.0, fmi3False, 0.0) != fmi3OK || exit_init(c) != fmi3OK) return 1;
        if (do_step(c, 0.0, 0.001, fmi3True, &event, &terminate, &early, &last) != fmi3OK) return 1;
        if (get_state(c, &state) != fmi3OK || free_state(c, &state) != fmi3OK) return 1;
        free_instance(c);
    }
    dlclose(library);
    return 0;
}

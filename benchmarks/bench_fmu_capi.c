/* Driver of benchmarks/bench_fmu.py: steps a reduced-model file through the C ABI with a
 * linear 1-200 Hz sine sweep of the top seat (amplitude A, installed deflection D) at a
 * communication rate fs for a duration T, and prints the best CPU and wall time of `repeat`
 * runs (CPU time is the figure to trust on a shared machine). The sweep's samples are computed
 * before the clock starts: the timed loop is the element's calls only (a sin and a cos per
 * step would otherwise be a tenth of a cheap element's step). */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "coilspring/coilspring.h"

static double clock_s(clockid_t id) {
    struct timespec ts;
    clock_gettime(id, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int main(int argc, char** argv) {
    if (argc < 7) {
        fprintf(stderr, "usage: %s model.csrm fs duration amplitude preload repeat\n", argv[0]);
        return 2;
    }
    const double fs = atof(argv[2]), T = atof(argv[3]), A = atof(argv[4]), D = atof(argv[5]);
    const int repeat = atoi(argv[6]);
    cs_element* e = NULL;
    if (cs_element_open(argv[1], &e) != CS_OK) {
        fprintf(stderr, "%s\n", cs_last_error());
        return 1;
    }
    int m = 0, top = -1, P = 0;
    cs_element_seat_dof_count(e, &m);
    cs_element_point_count(e, &P);
    for (int i = 0; i < m; ++i) {
        const char* name;
        cs_element_seat_dof_name(e, i, &name);
        if (strcmp(name, "top_uz") == 0) top = i;
    }
    double *x = calloc(m, sizeof(double)), *v = calloc(m, sizeof(double)), *F = calloc(m, sizeof(double));
    double* S = calloc(7 * (P ? P : 1), sizeof(double));
    const long n = (long)llround(T * fs);
    const double h = 1.0 / fs, f0 = 1.0, f1 = 200.0, pi = 3.14159265358979323846;
    double *xs = malloc((n + 1) * sizeof(double)), *vs = malloc((n + 1) * sizeof(double));
    for (long k = 1; k <= n; ++k) {
        const double tk = k * h, phase = 2 * pi * (f0 * tk + 0.5 * (f1 - f0) / T * tk * tk);
        const double fade = tk < 0.1 ? sin(pi * tk / 0.2) * sin(pi * tk / 0.2) : 1.0;
        xs[k] = A * fade * sin(phase);
        vs[k] = A * fade * 2 * pi * (f0 + (f1 - f0) / T * tk) * cos(phase); /* fade's slope left out */
    }
    double best = 1e300, best_wall = 1e300, checksum = 0.0;
    int closed = 0;
    for (int r = 0; r < repeat; ++r) {
        cs_element_set_preload_deflection(e, D);
        x[top] = 0.0, v[top] = 2 * pi * f0 * A * 0.0;
        cs_element_set_seat_motion(e, x, v);
        cs_element_reset(e, 0.0);
        const double start = clock_s(CLOCK_PROCESS_CPUTIME_ID), start_wall = clock_s(CLOCK_MONOTONIC);
        double t = 0.0;
        checksum = 0.0;
        for (long k = 1; k <= n; ++k) {
            x[top] = xs[k], v[top] = vs[k];
            cs_element_set_seat_motion(e, x, v);
            if (cs_element_do_step(e, t, h) != CS_OK) {
                fprintf(stderr, "step %ld: %s\n", k, cs_last_error());
                return 1;
            }
            t += h;
            cs_element_seat_forces(e, F);
            if (P) cs_element_stress(e, S);
            cs_element_closed_contacts(e, &closed);
            checksum += F[top];
        }
        const double cpu = clock_s(CLOCK_PROCESS_CPUTIME_ID) - start, wall = clock_s(CLOCK_MONOTONIC) - start_wall;
        if (cpu < best) best = cpu;
        if (wall < best_wall) best_wall = wall;
    }
    long events = 0;
    cs_element_contact_events(e, &events);
    printf("%.9f %.9f %ld %.6g %ld\n", best, best_wall, n, checksum, events);
    cs_element_free(e);
    free(xs), free(vs), free(x), free(v), free(F), free(S);
    return 0;
}

/* The C ABI from C: a chain with coil contact and a flexible spring stepped through a sampled
 * sine sweep (make_reference.py); the seat forces must equal Python's simulate() on the same
 * sampled input to 1e-6 of the peak force (both integrate the same cubic spline exactly to
 * rtol 1e-10). Also: status codes and messages for bad input, rollback. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "coilspring/coilspring.h"

static int failures = 0;
#define CHECK(cond, ...)                                  \
    do {                                                  \
        if (!(cond)) {                                    \
            ++failures;                                   \
            fprintf(stderr, "FAIL %s:%d: ", __FILE__, __LINE__); \
            fprintf(stderr, __VA_ARGS__);                 \
            fprintf(stderr, "\n");                        \
        }                                                 \
    } while (0)

static void run_case(const char* dir, const char* name) {
    char path[1024];
    snprintf(path, sizeof path, "%s/%s.txt", dir, name);
    FILE* f = fopen(path, "r");
    CHECK(f != NULL, "cannot open %s", path);
    if (!f) return;
    int n = 0, top = 0;
    double h = 0, preload = 0, t_end = 0;
    if (fscanf(f, "%d %lf %d %lf %lf", &n, &h, &top, &preload, &t_end) != 5) {
        CHECK(0, "bad header in %s", path);
        fclose(f);
        return;
    }
    double* data = malloc(sizeof(double) * 4 * (size_t)n);
    for (int k = 0; k < 4 * n; ++k)
        if (fscanf(f, "%lf", &data[k]) != 1) {
            CHECK(0, "bad data in %s (value %d)", path, k);
            fclose(f);
            free(data);
            return;
        }
    fclose(f);

    snprintf(path, sizeof path, "%s/%s.csrm", dir, name);
    cs_element* e = NULL;
    cs_status st = cs_element_open(path, &e);
    CHECK(st == CS_OK, "open %s: %s", path, cs_last_error());
    if (st != CS_OK) return;
    int m = 0;
    cs_element_seat_dof_count(e, &m);
    const char* label = NULL;
    cs_element_seat_dof_name(e, top, &label);
    CHECK(label && strcmp(label, "top_uz") == 0, "seat DOF %d is %s", top, label ? label : "?");
    int bottom = -1;
    for (int i = 0; i < m; ++i) {
        cs_element_seat_dof_name(e, i, &label);
        if (strcmp(label, "bottom_uz") == 0) bottom = i;
    }
    double* x = calloc((size_t)m, sizeof(double));
    double* v = calloc((size_t)m, sizeof(double));
    double* F = calloc((size_t)m, sizeof(double));
    CHECK(cs_element_set_preload_deflection(e, preload) == CS_OK, "%s", cs_last_error());
    x[top] = data[0], v[top] = data[1];
    cs_element_set_seat_motion(e, x, v);
    CHECK(cs_element_reset(e, 0.0) == CS_OK, "reset: %s", cs_last_error());
    double peak = 0, worst = 0, t = 0;
    for (int k = 0; k < n; ++k) {
        if (k > 0) {
            x[top] = data[4 * k], v[top] = data[4 * k + 1];
            cs_element_set_seat_motion(e, x, v);
            st = cs_element_do_step(e, t, h);
            CHECK(st == CS_OK, "step %d: %s", k, cs_last_error());
            t += h;
        }
        cs_element_seat_forces(e, F);
        const double ref_top = data[4 * k + 2], ref_bottom = data[4 * k + 3];
        peak = fmax(peak, fmax(fabs(ref_top), fabs(ref_bottom)));
        if (k * h <= t_end + 1e-12) worst = fmax(worst, fmax(fabs(F[top] - ref_top), fabs(F[bottom] - ref_bottom)));
    }
    printf("%s: %d steps, compared through t = %.4g s, peak force %.6g N, largest difference to simulate %.3g N "
           "(%.3g of peak)\n", name, n - 1, t_end, peak, worst, worst / peak);
    CHECK(worst <= 1e-6 * peak, "%s: difference %.3g N exceeds 1e-6 x peak %.6g N", name, worst, peak);

    /* Rollback: state, step, state back, step again: identical forces. */
    size_t size = 0;
    cs_element_state_size(e, &size);
    double* saved = malloc(sizeof(double) * size);
    CHECK(cs_element_get_state(e, saved, size) == CS_OK, "%s", cs_last_error());
    x[top] = 0.5 * data[4 * (n - 1)];
    cs_element_set_seat_motion(e, x, v);
    cs_element_do_step(e, t, h);
    cs_element_seat_forces(e, F);
    const double first = F[top];
    CHECK(cs_element_set_state(e, saved, size) == CS_OK, "%s", cs_last_error());
    cs_element_set_seat_motion(e, x, v);  /* the state holds the old inputs: set them again */
    cs_element_do_step(e, t, h);
    cs_element_seat_forces(e, F);
    CHECK(F[top] == first, "rollback: %.17g vs %.17g", F[top], first);
    CHECK(cs_element_set_state(e, saved, size - 1) == CS_INVALID_ARGUMENT, "short state accepted");

    /* Bad input: a status and a message, never a crash. */
    x[top] = NAN;
    CHECK(cs_element_set_seat_motion(e, x, v) == CS_INVALID_ARGUMENT, "NaN accepted");
    CHECK(strstr(cs_last_error(), "seat displacement") != NULL, "message: %s", cs_last_error());
    CHECK(cs_element_do_step(e, t + h, -h) == CS_INVALID_ARGUMENT, "negative step accepted");
    CHECK(strstr(cs_last_error(), "step size") != NULL, "message: %s", cs_last_error());
    CHECK(cs_element_seat_forces(NULL, F) == CS_INVALID_ARGUMENT, "NULL element accepted");
    free(saved), free(x), free(v), free(F), free(data);
    cs_element_free(e);
}

int main(int argc, char** argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: %s reference-dir\n", argv[0]);
        return 2;
    }
    CHECK(cs_abi_version() == COILSPRING_C_ABI_VERSION, "ABI version");
    CHECK(strcmp(cs_version(), "0.1.0") == 0, "version %s", cs_version());
    cs_element* e = NULL;
    CHECK(cs_element_open("/nonexistent/spring.csrm", &e) == CS_FILE_ERROR && e == NULL, "missing file");
    CHECK(strstr(cs_last_error(), "cannot be opened") != NULL, "message: %s", cs_last_error());
    run_case(argv[1], "chain");
    run_case(argv[1], "flexible");
    if (failures) fprintf(stderr, "%d check(s) failed\n", failures);
    return failures ? 1 : 0;
}

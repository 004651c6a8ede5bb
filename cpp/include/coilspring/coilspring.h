/* coilspring C ABI: the spring force element (a reduced-model file run by the caller's clock)
 * for embedding in C, C++, Fortran or a multibody code. Pure C; no C++ exception crosses it.
 * docs/fmu.md describes the variables and the interpolation inside a step.
 *
 *   cs_element* e;
 *   if (cs_element_open("spring.csrm", &e) != CS_OK) puts(cs_last_error());
 *   cs_element_set_preload_deflection(e, 0.05);
 *   cs_element_reset(e, 0.0);
 *   for (k...) { cs_element_set_seat_motion(e, x, v); cs_element_do_step(e, t, h); cs_element_seat_forces(e, f); }
 *   cs_element_free(e);
 *
 * Arrays of seat DOFs have cs_element_seat_dof_count() entries in the model's order
 * (cs_element_seat_dof_name()); stresses 7 per point (von Mises, xx, yy, zz, xy, yz, zx) [Pa].
 * Units are SI: m, rad, m/s, rad/s, N, N m. Instances are independent: different instances
 * may be used from different threads at the same time; one instance from one thread at a time.
 */
#ifndef COILSPRING_H
#define COILSPRING_H

#include <stddef.h>

#if defined(_WIN32)
#define COILSPRING_API __declspec(dllexport)
#else
#define COILSPRING_API __attribute__((visibility("default")))
#endif

#ifdef __cplusplus
extern "C" {
#endif

#define COILSPRING_C_ABI_VERSION 1

typedef enum {
    CS_OK = 0,
    CS_INVALID_ARGUMENT = 1, /* a parameter out of its range (NaN, negative step, wrong size) */
    CS_FILE_ERROR = 2,       /* missing, truncated, corrupted or foreign reduced-model file */
    CS_SOLVER_ERROR = 3,     /* the integrator failed */
    CS_INTERNAL_ERROR = 4    /* anything else (out of memory) */
} cs_status;

typedef struct cs_element cs_element; /* opaque */

/* Library version ("0.1.0") and the C ABI version (COILSPRING_C_ABI_VERSION). */
COILSPRING_API const char* cs_version(void);
COILSPRING_API int cs_abi_version(void);
/* The message of the last failed call on this thread ("" if none). Valid until the next call. */
COILSPRING_API const char* cs_last_error(void);

COILSPRING_API cs_status cs_element_open(const char* path, cs_element** out);
COILSPRING_API void cs_element_free(cs_element* e);

COILSPRING_API cs_status cs_element_seat_dof_count(const cs_element* e, int* count);
COILSPRING_API cs_status cs_element_seat_dof_name(const cs_element* e, int index, const char** name);
COILSPRING_API cs_status cs_element_point_count(const cs_element* e, int* count);
COILSPRING_API cs_status cs_element_point_name(const cs_element* e, int index, const char** name);
COILSPRING_API cs_status cs_element_contact_count(const cs_element* e, int* count);
COILSPRING_API cs_status cs_element_kind(const cs_element* e, const char** kind);

/* Static preload (top seat axial; > 0 compresses), effective at the next reset. */
COILSPRING_API cs_status cs_element_set_preload_deflection(cs_element* e, double deflection);
COILSPRING_API cs_status cs_element_set_preload_force(cs_element* e, double force);
COILSPRING_API cs_status cs_element_preload_deflection(const cs_element* e, double* deflection);

/* Seat displacement x and velocity v at the end of the next step (relative to the installed
 * position); before a reset, the motion at the start time. */
COILSPRING_API cs_status cs_element_set_seat_motion(cs_element* e, const double* x, const double* v);
/* Quasi-static start at time t0 for the seat motion last set (zero: at rest, installed). */
COILSPRING_API cs_status cs_element_reset(cs_element* e, double t0);
/* Advances from t (the element's time) to t + h, h > 0. */
COILSPRING_API cs_status cs_element_do_step(cs_element* e, double t, double h);
COILSPRING_API cs_status cs_element_time(const cs_element* e, double* t);

/* Outputs at the element's time. Forces: on each seat DOF's body (N or N m). */
COILSPRING_API cs_status cs_element_seat_forces(cs_element* e, double* forces);
COILSPRING_API cs_status cs_element_stress(const cs_element* e, double* stress);
COILSPRING_API cs_status cs_element_closed_contacts(const cs_element* e, int* closed);
/* Contact events (a contact closing or opening) since the last reset. */
COILSPRING_API cs_status cs_element_contact_events(const cs_element* e, long* events);
/* d forces / d seat displacements (count x count, column-major): the static stiffness. */
COILSPRING_API cs_status cs_element_force_jacobian(const cs_element* e, double* jacobian);

/* The whole internal state as doubles, for rollback. */
COILSPRING_API cs_status cs_element_state_size(const cs_element* e, size_t* size);
COILSPRING_API cs_status cs_element_get_state(const cs_element* e, double* state, size_t size);
COILSPRING_API cs_status cs_element_set_state(cs_element* e, const double* state, size_t size);

#ifdef __cplusplus
}
#endif
#endif /* COILSPRING_H */

/**
 * @file ref_passive.c
 * @brief The benchmark's independent C reference: the passive seat's closed loop as a plain C loop.
 *
 * The same physics as mrseat.models.plant.Plant.step for the Table 4 seat (two nodes) and the paper's Bouc-Wen
 * damper (n = 1) at a constant coil current behind a first-order driver, with end stops: each control
 * period split into sub-steps, the seat advanced with its exact discrete model (Phi, G_z0, G_v0, G_F: the
 * plant's own matrices, passed in), the damper force by Heun's method with the hysteresis advanced exactly
 * over each sub-step's relative displacement. Written from the equations in docs/modelling.md, not from
 * the Python or the compiled loop, so tools/bench/bench_loop.py can say how far each path is from what
 * the same physics costs in C, and check that they agree.
 *
 * Built by the benchmark with the host compiler (-O2, no -ffast-math) into a shared library and called
 * through ctypes: ref_passive_run() returns the elapsed CPU time of the loop [ns] and fills x_rel.
 */
#include <math.h>
#include <stddef.h>
#include <time.h>

/* dz/dx = A - (gamma sgn(dx) + beta sgn(z)) z: exact over a monotonic dx, at most one zero crossing */
static double hyst(double A, double beta, double gamma, double z, double dx)
{
    if (dx == 0.0) {
        return z;
    }
    const double s = (dx > 0.0) ? 1.0 : -1.0;
    if (z == 0.0 || ((z > 0.0) == (s > 0.0))) {
        const double k = (gamma + beta) * s;
        const double zeq = A / k;
        return zeq + (z - zeq) * exp(-k * dx);
    }
    const double k1 = (gamma - beta) * s;
    double u0;
    if (fabs(k1) < 1e-12) {
        u0 = -z / A;
    } else {
        const double arg = 1.0 - k1 * z / A;
        if (arg <= 0.0) {
            const double zeq = A / k1;
            return zeq + (z - zeq) * exp(-k1 * dx);
        }
        u0 = log(arg) / k1;
    }
    if ((dx - u0) * s <= 0.0) {
        if (fabs(k1) < 1e-12) {
            return z + A * dx;
        }
        const double zeq = A / k1;
        return zeq + (z - zeq) * exp(-k1 * dx);
    }
    const double k2 = (gamma + beta) * s;
    return (A / k2) * (1.0 - exp(-k2 * (dx - u0)));
}

/**
 * n periods of dt [s], nsub sub-steps each; disc: 4 x 7 row-major (Phi | G_z0 | G_v0 | G_F) of one
 * sub-step; bw: c0a c0b c0c ala alb alc k0 x0 beta gamma A (mm, N, A); current [A], tau [s] the driver;
 * stops: enabled, limit [m], stiffness [N/m]; z0 [nz] the base displacement at fs_in [Hz]; v_start [m/s]
 * the floor's velocity at t = 0 (the seat starts at rest on the floor, moving with it);
 * x_rel [n] out: the deflection at the end of each period [m]. Returns the loop's CPU time [ns].
 */
long long ref_passive_run(int n, double dt, int nsub, const double *disc, const double *bw, double current,
                          double tau, const double *stops, const double *z0, int nz, double fs_in, double v_start,
                          double *x_rel)
{
    struct timespec t0, t1;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t0);
    const double h = dt / nsub;
    double x[4] = {z0[0], z0[0], v_start, v_start}; /* at rest on the floor, moving with it */
    double z = 0.0, i_f = 0.0, t = 0.0, zb = z0[0], v0 = v_start;
    const double e = (tau > 0.0) ? exp(-h / tau) : 0.0;
    const double g = (tau > 0.0) ? tau / h * (1.0 - e) : 0.0;
    for (int k = 0; k < n; k++) {
        const double tk = t;
        for (int j = 1; j <= nsub; j++) {
            const double tn = tk + j * h;
            const double u = tn * fs_in;
            const int ib = (int)u;
            const double zbn = (ib >= nz - 1) ? z0[nz - 1] : z0[ib] + (u - ib) * (z0[ib + 1] - z0[ib]);
            v0 = (zbn - zb) / h;
            double iu;
            if (tau > 0.0) {
                iu = current + (i_f - current) * g;
                i_f = current + (i_f - current) * e;
            } else {
                iu = i_f = current;
            }
            const double xr = x[1] - zb;
            const double c0 = bw[0] + iu * (bw[1] + iu * bw[2]);
            const double al = bw[3] + iu * (bw[4] + iu * bw[5]);
            double f = c0 * (1000.0 * (x[3] - v0)) + bw[6] * (1000.0 * xr - bw[7]) + al * z;
            double fst = 0.0;
            if (stops[0] != 0.0 && fabs(xr) > stops[1]) {
                fst = stops[2] * (fabs(xr) - stops[1]) * (xr > 0 ? 1.0 : -1.0);
            }
            double nx[4];
            for (int r = 0; r < 4; r++) {
                const double *p = disc + 7 * r;
                nx[r] = p[0] * x[0] + p[1] * x[1] + p[2] * x[2] + p[3] * x[3] + p[4] * zb + p[5] * v0 + p[6] * (f + fst);
            }
            const double xr1 = nx[1] - zbn;
            const double z1 = hyst(bw[10], bw[8], bw[9], z, 1000.0 * (xr1 - xr));
            const double f1 = c0 * (1000.0 * (nx[3] - v0)) + bw[6] * (1000.0 * xr1 - bw[7]) + al * z1;
            const double df = 0.5 * (f1 - f);
            for (int r = 0; r < 4; r++) {
                x[r] = nx[r] + disc[7 * r + 6] * df;
            }
            z = hyst(bw[10], bw[8], bw[9], z, 1000.0 * ((x[1] - zbn) - xr));
            zb = zbn;
            t = tn;
        }
        x_rel[k] = x[1] - zb;
    }
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t1);
    return (long long)(t1.tv_sec - t0.tv_sec) * 1000000000LL + (t1.tv_nsec - t0.tv_nsec);
}

/*
 * One quadlab flight written out in plain C: the reference that
 * bench/compare.py times `quadlab run` against (issue 15, target 1).
 *
 * The flight is the one `quadlab run` flies for a scenario with
 * plant = "nonlinear" (crates/quadlab/src/plants/quaternion.rs): the rigid
 * body with a unit-quaternion attitude, Table I parameters, zero drag, ideal
 * rotors without limits; RK4 at dt with the wrench held over the four stages
 * (zero-order hold), the quaternion renormalized after each step; the LQR
 * tracking law U = U_hover - K (x - x_ref) (yaw error wrapped into [-pi, pi))
 * on the ZYX Euler view of the state at every step, through the mixer's
 * inverse for the rotor speeds (their signed sum Omega_r drives the
 * gyroscopic terms); the 12-state view logged to memory every `log_every`
 * steps (plus the last state) and written out as text at the end.
 *
 * The equations are those of the module docs of plants/quaternion.rs,
 * model/dynamics.rs (RigidBody) and model/mixer.rs, written with the same
 * precomputed coefficients (1/m, 1/I, (Iyy - Izz)/Ixx, Jr/Ixx, ...) and in
 * the same order of operations, so that built without contraction
 * (-ffp-contract=off) it differs from quadlab only where glibc's atan2, sin
 * and cos round differently from the libm crate's (at most an ulp); with
 * gcc's default contraction under -march=native it also fuses
 * multiply-adds. The gain K is read, not designed: the Riccati solution is
 * not part of the flight.
 *
 * Usage: flight INPUT OUTPUT
 *   INPUT : whitespace-separated numbers:
 *           dt steps log_every, x0[12], x_ref[12], K[4][12] (row-major),
 *           states in eq. (13) order [x y z phi theta psi vx vy vz p q r];
 *           optionally then N and N masses (kg): a sweep (below).
 *   OUTPUT: one line per logged sample, "t x y z phi theta psi vx vy vz p q
 *           r" with %.17g (round-trips every double).
 *
 * A sweep (issue 15, target 2; bench/compare.py --vs-c-sweep): N flights
 * one after the other on one core, flight i on a vehicle of mass m_i (the
 * other parameters Table I's) under the same gain, designed on the
 * nominal vehicle (hover thrust MASS * G), each logged to memory at
 * log_every as above (one buffer, reused: a sweep keeps no trajectory).
 * OUTPUT is then one line per flight, "m x y z ... r" of its final state.
 * Build:  cc -O3 -march=native -o flight flight.c -lm
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

/* Paper Table I (model/params.rs defaults). */
static const double MASS = 1.0, ARM = 0.225, KF = 9.8e-6, KM = 1.6e-7;
static const double IXX = 0.0035, IYY = 0.0035, IZZ = 0.005, G = 9.81;
static const double JR = 3.357e-5;

enum { X, Y, Z, PHI, THETA, PSI, VX, VY, VZ, P, Q, R };
/* Quaternion-plant state: position 0..2, quaternion 3..6, velocity 7..9,
 * body rates 10..12. */
enum { NS = 13 };

struct body {
    double inv_mass, inv_i[3], coupling[3], gyro[2];
};

struct wrench {
    double u[4];    /* thrust, roll, pitch, yaw torque */
    double omega_r; /* w1 - w2 + w3 - w4 */
};

static void derivative(const struct body *b, const double *s,
                       const struct wrench *w, double *ds) {
    double qw = s[3], qx = s[4], qy = s[5], qz = s[6];
    double p = s[10], q = s[11], r = s[12];
    /* R e3, the body z axis in inertial axes */
    double re3x = 2.0 * (qx * qz + qw * qy);
    double re3y = 2.0 * (qy * qz - qw * qx);
    double re3z = 1.0 - 2.0 * (qx * qx + qy * qy);
    double f_m = w->u[0] * b->inv_mass;
    ds[0] = s[7];
    ds[1] = s[8];
    ds[2] = s[9];
    ds[3] = -0.5 * (qx * p + qy * q + qz * r);
    ds[4] = 0.5 * (qw * p + qy * r - qz * q);
    ds[5] = 0.5 * (qw * q + qz * p - qx * r);
    ds[6] = 0.5 * (qw * r + qx * q - qy * p);
    ds[7] = re3x * f_m;
    ds[8] = re3y * f_m;
    ds[9] = -G + re3z * f_m;
    ds[10] = b->coupling[0] * q * r - b->gyro[0] * q * w->omega_r + w->u[1] * b->inv_i[0];
    ds[11] = b->coupling[1] * p * r + b->gyro[1] * p * w->omega_r + w->u[2] * b->inv_i[1];
    ds[12] = b->coupling[2] * p * q + w->u[3] * b->inv_i[2];
}

static void rk4(const struct body *b, double *s, const struct wrench *w, double dt) {
    double k1[NS], k2[NS], k3[NS], k4[NS], tmp[NS];
    double h2 = 0.5 * dt;
    derivative(b, s, w, k1);
    for (int i = 0; i < NS; i++) tmp[i] = s[i] + k1[i] * h2;
    derivative(b, tmp, w, k2);
    for (int i = 0; i < NS; i++) tmp[i] = s[i] + k2[i] * h2;
    derivative(b, tmp, w, k3);
    for (int i = 0; i < NS; i++) tmp[i] = s[i] + k3[i] * dt;
    derivative(b, tmp, w, k4);
    for (int i = 0; i < NS; i++)
        s[i] = s[i] + (k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]) * (dt / 6.0);
    double n = s[3] * s[3] + s[4] * s[4] + s[5] * s[5] + s[6] * s[6];
    double inv = 1.0 / sqrt(n);
    for (int i = 3; i < 7; i++) s[i] *= inv;
}

/* The 12-state view: ZYX Euler angles from the rotation matrix. */
static void view(const double *s, double *x) {
    double qw = s[3], qx = s[4], qy = s[5], qz = s[6];
    double r00 = 1.0 - 2.0 * (qy * qy + qz * qz);
    double r10 = 2.0 * (qx * qy + qw * qz);
    double r20 = 2.0 * (qx * qz - qw * qy);
    double r21 = 2.0 * (qy * qz + qw * qx);
    double r22 = 1.0 - 2.0 * (qx * qx + qy * qy);
    x[X] = s[0];
    x[Y] = s[1];
    x[Z] = s[2];
    x[PHI] = atan2(r21, r22);
    x[THETA] = atan2(-r20, sqrt(r00 * r00 + r10 * r10));
    x[PSI] = atan2(r10, r00);
    for (int i = 0; i < 3; i++) {
        x[VX + i] = s[7 + i];
        x[P + i] = s[10 + i];
    }
}

static void embed(const double *x, double *s) {
    double sf = sin(0.5 * x[PHI]), cf = cos(0.5 * x[PHI]);
    double st = sin(0.5 * x[THETA]), ct = cos(0.5 * x[THETA]);
    double sp = sin(0.5 * x[PSI]), cp = cos(0.5 * x[PSI]);
    for (int i = 0; i < 3; i++) {
        s[i] = x[X + i];
        s[7 + i] = x[VX + i];
        s[10 + i] = x[P + i];
    }
    s[3] = cf * ct * cp + sf * st * sp;
    s[4] = sf * ct * cp - cf * st * sp;
    s[5] = cf * st * cp + sf * ct * sp;
    s[6] = cf * ct * sp - sf * st * cp;
}

/* Into [-pi, pi), pi kept as pi (controllers/cascade.rs wrap_angle). */
static double wrap_angle(double a) {
    const double PI = 3.14159265358979323846, TAU = 2.0 * PI;
    double s = a + PI;
    double m = s;
    if (!(s >= 0.0 && s < TAU)) { /* Rust's rem_euclid */
        m = fmod(s, TAU);
        if (m < 0.0) m += TAU;
    }
    double w = m - PI;
    return w == -PI ? PI : w;
}

/* Mixer inverse without limits: the rotor speeds of the commanded wrench
 * (applied as commanded) and their signed sum. */
static void mix(const double *u, struct wrench *w) {
    double S = u[0] * (1.0 / KF), a = u[1] * (1.0 / (ARM * KF));
    double b = u[2] * (1.0 / (ARM * KF)), c = u[3] * (1.0 / KM);
    double sq[4] = {
        S / 4.0 + 0.5 * b + 0.25 * c,
        S / 4.0 - 0.5 * a - 0.25 * c,
        S / 4.0 - 0.5 * b + 0.25 * c,
        S / 4.0 + 0.5 * a - 0.25 * c,
    };
    double om[4];
    for (int i = 0; i < 4; i++) om[i] = copysign(sqrt(fabs(sq[i])), sq[i]);
    for (int i = 0; i < 4; i++) w->u[i] = u[i];
    w->omega_r = om[0] - om[1] + om[2] - om[3];
}

static void die(const char *msg) {
    fprintf(stderr, "flight: %s\n", msg);
    exit(2);
}

/* Flies one flight of `steps` RK4 steps from x0 (nominal hover thrust
 * u_hover) on body b, logging every log_every steps (and the last state)
 * into log (13 doubles per sample); leaves the final 12-state in x and
 * returns the number of samples logged. */
static long fly(const struct body *b, double u_hover, const double *x0,
                const double *xref, double k[4][12], double dt, long steps,
                long log_every, double *log, double *x) {
    long n = 0;
    double s[NS];
    embed(x0, s);
    for (int i = 0; i < 12; i++) x[i] = x0[i];
    for (long step = 0; step < steps; step++) {
        double t = (double)step * dt;
        double e[12], u[4];
        for (int i = 0; i < 12; i++) e[i] = x[i] - xref[i];
        e[PSI] = wrap_angle(e[PSI]);
        for (int r = 0; r < 4; r++) {
            double acc = k[r][0] * e[0];
            for (int j = 1; j < 12; j++) acc += k[r][j] * e[j];
            u[r] = (r == 0 ? u_hover : 0.0) - acc;
        }
        struct wrench w;
        mix(u, &w);
        if (step % log_every == 0) {
            double *row = log + 13 * n++;
            row[0] = t;
            for (int i = 0; i < 12; i++) row[1 + i] = x[i];
        }
        rk4(b, s, &w, dt);
        view(s, x);
        for (int i = 0; i < 12; i++)
            if (!isfinite(x[i])) die("the flight diverged");
    }
    double t_end = (double)steps * dt;
    if (log[13 * (n - 1)] < t_end) {
        double *row = log + 13 * n++;
        row[0] = t_end;
        for (int i = 0; i < 12; i++) row[1 + i] = x[i];
    }
    return n;
}

static struct body body_of(double mass) {
    struct body b = {
        .inv_mass = 1.0 / mass,
        .inv_i = {1.0 / IXX, 1.0 / IYY, 1.0 / IZZ},
        .coupling = {(IYY - IZZ) / IXX, (IZZ - IXX) / IYY, (IXX - IYY) / IZZ},
        .gyro = {JR / IXX, JR / IYY},
    };
    return b;
}

int main(int argc, char **argv) {
    if (argc != 3) die("usage: flight INPUT OUTPUT");
    FILE *in = fopen(argv[1], "r");
    if (!in) die("cannot open INPUT");
    double dt, x0[12], xref[12], k[4][12];
    long steps, log_every, flights = 0;
    int ok = fscanf(in, "%lf %ld %ld", &dt, &steps, &log_every) == 3;
    for (int i = 0; ok && i < 12; i++) ok = fscanf(in, "%lf", &x0[i]) == 1;
    for (int i = 0; ok && i < 12; i++) ok = fscanf(in, "%lf", &xref[i]) == 1;
    for (int i = 0; ok && i < 48; i++) ok = fscanf(in, "%lf", &k[i / 12][i % 12]) == 1;
    double *masses = NULL;
    if (ok && fscanf(in, "%ld", &flights) == 1) {
        masses = flights > 0 ? malloc(sizeof(double) * (size_t)flights) : NULL;
        ok = masses != NULL;
        for (long i = 0; ok && i < flights; i++)
            ok = fscanf(in, "%lf", &masses[i]) == 1 && masses[i] > 0.0;
    }
    fclose(in);
    if (!ok || !(dt > 0.0) || steps < 1 || log_every < 1) die("bad INPUT");

    const double u_hover = MASS * G;
    long samples = steps / log_every + 2;
    double *log = malloc(sizeof(double) * 13 * (size_t)samples);
    if (!log) die("out of memory");
    double x[12];
    FILE *out = fopen(argv[2], "w");
    if (!out) die("cannot open OUTPUT");
    if (masses) {
        for (long f = 0; f < flights; f++) {
            struct body b = body_of(masses[f]);
            fly(&b, u_hover, x0, xref, k, dt, steps, log_every, log, x);
            fprintf(out, "%.17g", masses[f]);
            for (int i = 0; i < 12; i++) fprintf(out, " %.17g", x[i]);
            fputc('\n', out);
        }
    } else {
        struct body b = body_of(MASS);
        long n = fly(&b, u_hover, x0, xref, k, dt, steps, log_every, log, x);
        for (long i = 0; i < n; i++) {
            for (int j = 0; j < 13; j++)
                fprintf(out, j ? " %.17g" : "%.17g", log[13 * i + j]);
            fputc('\n', out);
        }
    }
    if (fclose(out) != 0) die("cannot write OUTPUT");
    free(log);
    free(masses);
    return 0;
}

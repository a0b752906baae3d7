/* The single-surface contact's per-step arithmetic, compiled: SurfaceContact.patches() and
 * SurfaceContact.forces() of intruder_contact.py, operation for operation in the same order, so
 * that both give the same numbers (tests/test_surface_kernel.py compares them). numpy stays the
 * reference; this file only removes the ~50 numpy calls a step whose fixed cost dominated at tens
 * of contacts. No Python API: loaded with ctypes by surface_kernel.py, built by it with cc. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

typedef int64_t i64;

/* numpy's einsum("ij,ij->i") over 3 columns adds the first and third products first (measured on
 * numpy 1.24 and 2.4); the same order here gives the same bits */
static double dot3(const double *a, const double *b) { return (a[0] * b[0] + a[2] * b[2]) + a[1] * b[1]; }

static double norm3(const double *a) { return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

static void cross3(const double *u, const double *v, double *o) {
    o[0] = u[1] * v[2] - u[2] * v[1];
    o[1] = u[2] * v[0] - u[0] * v[2];
    o[2] = u[0] * v[1] - u[1] * v[0];
}

/* Ericson's closest point, as closest_point_table (the later regions override the earlier). */
static void closest_point(const double *p, const double *a, const double *ab, const double *ac, double abab,
                          double acac, double abac, double *q, int *interior) {
    double ap[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
    double d1 = dot3(ab, ap), d2 = dot3(ac, ap);
    double d3 = d1 - abab, d4 = d2 - abac, d5 = d1 - abac, d6 = d2 - acac;
    double va = d3 * d6 - d5 * d4, vb = d5 * d2 - d1 * d6, vc = d1 * d4 - d3 * d2;
    double denom = va + vb + vc;
    double v = vb / denom, w = vc / denom;
    if ((vc <= 0) && (d1 >= 0) && (d3 <= 0)) { v = d1 / (d1 - d3); w = 0.0; }
    if ((vb <= 0) && (d2 >= 0) && (d6 <= 0)) { v = 0.0; w = d2 / (d2 - d6); }
    if ((va <= 0) && ((d4 - d3) >= 0) && ((d5 - d6) >= 0)) {
        double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        v = 1.0 - t; w = t;
    }
    if ((d1 <= 0) && (d2 <= 0)) { v = 0.0; w = 0.0; }
    if ((d3 >= 0) && (d4 <= d3)) { v = 1.0; w = 0.0; }
    if ((d6 >= 0) && (d5 <= d6)) { v = 0.0; w = 1.0; }
    for (int c = 0; c < 3; c++) q[c] = a[c] + ab[c] * v + ac[c] * w;
    *interior = (va > 0) && (vb > 0) && (vc > 0);
}

typedef struct {
    i64 pair;     /* index into the pair arrays */
    double d;     /* distance centre -> closest point */
} cand_t;

static int cand_cmp(const void *x, const void *y) {   /* by distance, then pair order (a stable sort) */
    const cand_t *a = x, *b = y;
    if (a->d < b->d) return -1;
    if (a->d > b->d) return 1;
    return (a->pair > b->pair) - (a->pair < b->pair);
}

typedef struct {   /* the law, as SurfaceContact.law */
    double young, poisson, ks_over_kn, friction, rolling_friction, R_eq, kn, beta, density, krot;
    int64_t hertz, flat, fixed_kn;   /* model hertz; R_eq None (a flat wall); a constant kn */
} law_t;

/* One step. Pairs are sphere-major and ascending (SurfaceContact.rebuild). prev_*: the last step's
 * contacts in their order (sphere id, normal, shear spring, rolling spring). Writes up to cap
 * contacts in patches()' order (round by round, spheres ascending): their near index k, slot,
 * springs Fs and M after this step, force Fc and torque Tc on the sphere, contact point, normal,
 * sliding flag; per sphere (n rows) the summed F and T; the intruder's Fint and Tint; counters
 * {multi_patch, dropped_pairs}. Returns the number of contacts, or -1 when cap is too small. */
i64 surface_step(i64 n, const double *rel, const double *vel, const double *angvel, const double *r_near,
                 const i64 *near_id,
                 i64 npair, const i64 *pair_sphere, const double *pa, const double *pab, const double *pac,
                 const double *pabab, const double *pacac, const double *pabac,
                 const law_t *L, const double *v_int, double dt, double patch_cos, i64 max_patches,
                 i64 nprev, const i64 *prev_id, const double *prev_n, const double *prev_Fs, const double *prev_M,
                 i64 cap, i64 *out_k, i64 *out_slot, double *out_n, double *out_Fs, double *out_M,
                 double *out_Fc, double *out_Tc, double *out_cpt, double *out_delta, uint8_t *out_slide,
                 double *sph_F, double *sph_T, double *Fint, double *Tint, i64 *counters) {
    /* closest points and the candidates: penetrating, inside the face or the sphere's deepest pair */
    double *qq = malloc(sizeof(double) * 3 * (npair ? npair : 1));
    double *dd = malloc(sizeof(double) * (npair ? npair : 1));
    int *inside = malloc(sizeof(int) * (npair ? npair : 1));
    cand_t *cand = malloc(sizeof(cand_t) * (npair ? npair : 1));
    double *nrm = malloc(sizeof(double) * 3 * (npair ? npair : 1));
    uint8_t *assigned = malloc(npair ? npair : 1);
    i64 *cstart = malloc(sizeof(i64) * (n + 1));
    i64 *seed = malloc(sizeof(i64) * (n * max_patches + 1));   /* per sphere, its seeds' candidate index */
    i64 *nseed = calloc(n + 1, sizeof(i64));
    i64 nc = 0, ncand = 0, dropped = 0;
    for (i64 p = 0; p < npair; p++) {
        i64 s = pair_sphere[p];
        double dp[3];
        closest_point(rel + 3 * s, pa + 3 * p, pab + 3 * p, pac + 3 * p, pabab[p], pacac[p], pabac[p], qq + 3 * p, inside + p);
        for (int c = 0; c < 3; c++) dp[c] = rel[3 * s + c] - qq[3 * p + c];
        dd[p] = norm3(dp);
    }
    /* candidates grouped by sphere (pairs are sphere-major), each group sorted by depth */
    i64 p = 0;
    for (i64 s = 0; s < n; s++) {
        cstart[s] = ncand;
        i64 deep = -1;
        i64 p0 = p;
        int any_pen = 0;
        for (; p < npair && pair_sphere[p] == s; p++) {
            if (deep < 0 || dd[p] < dd[deep]) deep = p;
            if (dd[p] < r_near[s]) any_pen = 1;
        }
        if (!any_pen) continue;
        for (i64 q = p0; q < p; q++) {
            if (dd[q] < r_near[s] && (inside[q] || q == deep)) {
                cand[ncand].pair = q; cand[ncand].d = dd[q]; ncand++;
            }
        }
        qsort(cand + cstart[s], ncand - cstart[s], sizeof(cand_t), cand_cmp);
    }
    cstart[n] = ncand;
    for (i64 c = 0; c < ncand; c++) {
        i64 q = cand[c].pair, s = pair_sphere[q];
        for (int j = 0; j < 3; j++) nrm[3 * c + j] = (rel[3 * s + j] - qq[3 * q + j]) / cand[c].d;
        assigned[c] = 0;
    }
    /* greedy patches: the deepest unassigned seeds a patch and takes every unassigned within the angle */
    for (i64 s = 0; s < n; s++) {
        for (i64 rnd = 0; rnd < max_patches; rnd++) {
            i64 sd = -1;
            for (i64 c = cstart[s]; c < cstart[s + 1]; c++) if (!assigned[c]) { sd = c; break; }
            if (sd < 0) break;
            for (i64 c = cstart[s]; c < cstart[s + 1]; c++)
                if (!assigned[c] && dot3(nrm + 3 * c, nrm + 3 * sd) > patch_cos) assigned[c] = 1;
            assigned[sd] = 1;
            seed[s * max_patches + rnd] = sd;
            nseed[s] = rnd + 1;
        }
        for (i64 c = cstart[s]; c < cstart[s + 1]; c++) if (!assigned[c]) dropped++;
    }
    i64 multi = 0;
    for (i64 rnd = 0; rnd < max_patches; rnd++)
        for (i64 s = 0; s < n; s++)
            if (nseed[s] > rnd) nc++;
    if (nc > cap) { nc = -1; goto done; }
    memset(sph_F, 0, sizeof(double) * 3 * n);
    memset(sph_T, 0, sizeof(double) * 3 * n);
    for (int j = 0; j < 3; j++) { Fint[j] = 0.0; Tint[j] = 0.0; }
    {
        i64 j = 0;
        uint8_t *used = calloc(nprev ? nprev : 1, 1);
        for (i64 rnd = 0; rnd < max_patches; rnd++) {
            for (i64 s = 0; s < n; s++) {
                if (nseed[s] <= rnd) continue;
                i64 c = seed[s * max_patches + rnd], q = cand[c].pair;
                if (rnd > 0) multi++;
                const double *nn = nrm + 3 * c;
                double rr = r_near[s], d = cand[c].d, delta = rr - d;
                double rstar = L->flat ? rr : rr * L->R_eq / (rr + L->R_eq);
                double kn, fn_el, ks, kr, cap_arm;
                if (L->hertz) {
                    double nu = L->poisson;
                    double kno = 4.0 / 3.0 * L->young / (2 * (1 - nu * nu)) * sqrt(rstar);
                    double sq = sqrt(delta);
                    fn_el = kno * delta * sq;
                    kn = 1.5 * kno * sq;
                    ks = 8 * L->young / (2 * (1 + nu)) / (2 * (2 - nu)) * sqrt(rstar) * sq;
                    kr = L->krot;
                    cap_arm = L->flat ? rr : 0.5 * (rr + L->R_eq);
                } else {
                    if (L->fixed_kn) kn = L->kn;
                    else kn = 2 * L->young * rr * (L->flat ? 1.0 : L->R_eq / (rr + L->R_eq));
                    fn_el = kn * delta;
                    ks = L->ks_over_kn * kn;
                    kr = 2.25 * kn * (L->rolling_friction * L->rolling_friction) * (rstar * rstar);
                    cap_arm = rr;
                }
                double arm[3], marm[3], wx[3], vc[3], vt[3];
                for (int e = 0; e < 3; e++) { arm[e] = (rr - 0.5 * delta) * nn[e]; marm[e] = -arm[e]; }
                cross3(angvel + 3 * s, marm, wx);
                for (int e = 0; e < 3; e++) vc[e] = vel[3 * s + e] + wx[e] - v_int[e];
                double vn = dot3(vc, nn);
                for (int e = 0; e < 3; e++) vt[e] = vc[e] - vn * nn[e];
                double fn = fn_el;
                double m = L->density * 4.0 / 3.0 * M_PI * (rr * rr * rr);
                if (L->beta > 0) {
                    fn = fn - 2 * L->beta * sqrt(kn * m) * vn;
                    if (!(fn >= 0.0)) fn = (fn != fn) ? fn : 0.0;   /* np.maximum(fn, 0): NaN stays NaN */
                }
                /* the springs of the previous step: the same sphere's closest patch within the angle */
                double Fs[3] = {0, 0, 0}, M[3] = {0, 0, 0};
                {
                    i64 best = -1;
                    double bc = patch_cos;
                    for (i64 t = 0; t < nprev; t++) {
                        if (prev_id[t] != near_id[s]) continue;
                        double cc = dot3(prev_n + 3 * t, nn);
                        if (cc > bc && !used[t]) { best = t; bc = cc; }
                    }
                    if (best >= 0) {
                        used[best] = 1;
                        for (int e = 0; e < 3; e++) { Fs[e] = prev_Fs[3 * best + e]; M[e] = prev_M[3 * best + e]; }
                    }
                }
                double *A[2] = {Fs, M};
                for (int a = 0; a < 2; a++) {   /* into the new tangent plane, magnitude kept */
                    double mag = norm3(A[a]), an = dot3(A[a], nn);
                    for (int e = 0; e < 3; e++) A[a][e] -= an * nn[e];
                    double newmag = norm3(A[a]);
                    double sc = newmag > 0 ? mag / newmag : 0.0;
                    for (int e = 0; e < 3; e++) A[a][e] *= sc;
                }
                for (int e = 0; e < 3; e++) Fs[e] -= (ks * dt) * vt[e];
                double cap_s = L->friction * fn, mag = norm3(Fs);
                int over_s = mag > cap_s;
                if (over_s) { double f = cap_s / mag; for (int e = 0; e < 3; e++) Fs[e] *= f; }
                double Fsa[3] = {Fs[0], Fs[1], Fs[2]};
                if (L->hertz && L->beta > 0 && !over_s) {
                    double g = 2 * L->beta * sqrt(ks * m);
                    for (int e = 0; e < 3; e++) Fsa[e] = Fs[e] - g * vt[e];
                }
                double wt[3], wn = dot3(angvel + 3 * s, nn);
                for (int e = 0; e < 3; e++) wt[e] = angvel[3 * s + e] - wn * nn[e];
                for (int e = 0; e < 3; e++) M[e] -= (kr * dt) * wt[e];
                double capm = L->rolling_friction * cap_arm * fn;
                mag = norm3(M);
                if (mag > capm) { double f = capm / (mag > 0 ? mag : 1); for (int e = 0; e < 3; e++) M[e] *= f; }
                double Fc[3], Tc[3], mFc[3], cpt[3], tt[3];
                for (int e = 0; e < 3; e++) Fc[e] = fn * nn[e] + Fsa[e];
                cross3(marm, Fc, Tc);
                for (int e = 0; e < 3; e++) { Tc[e] = Tc[e] + M[e]; cpt[e] = rel[3 * s + e] - arm[e]; mFc[e] = -Fc[e]; }
                cross3(cpt, mFc, tt);
                for (int e = 0; e < 3; e++) {
                    Fint[e] += Fc[e];
                    Tint[e] += tt[e] - M[e];
                    sph_F[3 * s + e] += Fc[e];
                    sph_T[3 * s + e] += Tc[e];
                    out_n[3 * j + e] = nn[e]; out_Fs[3 * j + e] = Fs[e]; out_M[3 * j + e] = M[e];
                    out_Fc[3 * j + e] = Fc[e]; out_Tc[3 * j + e] = Tc[e]; out_cpt[3 * j + e] = cpt[e];
                }
                out_k[j] = s; out_slot[j] = rnd; out_delta[j] = delta; out_slide[j] = (uint8_t)over_s;
                (void)q;
                j++;
            }
        }
        free(used);
        for (int e = 0; e < 3; e++) Fint[e] = -Fint[e];
    }
    counters[0] = multi; counters[1] = dropped;
done:
    free(qq); free(dd); free(inside); free(cand); free(nrm); free(assigned); free(cstart); free(seed); free(nseed);
    return nc;
}

/* SurfaceContact._near_triangles, compiled: for each point rel[k] the triangles whose centroid
 * lies within reach[k] + circ, from the 27 grid cells around its own (cells of size cell_h over
 * the dense box kmin .. kmin + dims - 1; cell_start/cell_tris: each cell's triangles, ascending).
 * Writes (sphere, triangle) pairs sphere-major with triangles ascending, as the numpy code; the
 * squared distance is summed in numpy's order. Returns the pair count, or minus the count needed
 * when it exceeds cap (nothing beyond cap written; call again with a larger buffer). */
static int cmp_i64(const void *x, const void *y) {
    i64 a = *(const i64 *)x, b = *(const i64 *)y;
    return (a > b) - (a < b);
}

i64 near_pairs(i64 n, const double *rel, const double *reach, double circ, double cell_h, const i64 *kmin,
               const i64 *dims, const i64 *cell_start, const i64 *cell_tris, const double *centroid,
               i64 cap, i64 *out_s, i64 *out_t) {
    i64 count = 0;
    for (i64 k = 0; k < n; k++) {
        const double *p = rel + 3 * k;
        i64 key[3];
        for (int c = 0; c < 3; c++) key[c] = (i64)floor(p[c] / cell_h);
        double lim = reach[k] + circ, lim2 = lim * lim;
        i64 first = count;
        for (int a = -1; a <= 1; a++) {
            i64 i = key[0] + a - kmin[0];
            if (i < 0 || i >= dims[0]) continue;
            for (int b = -1; b <= 1; b++) {
                i64 j = key[1] + b - kmin[1];
                if (j < 0 || j >= dims[1]) continue;
                for (int e = -1; e <= 1; e++) {
                    i64 l = key[2] + e - kmin[2];
                    if (l < 0 || l >= dims[2]) continue;
                    i64 cell = (i * dims[1] + j) * dims[2] + l;
                    for (i64 q = cell_start[cell]; q < cell_start[cell + 1]; q++) {
                        i64 t = cell_tris[q];
                        const double *cc = centroid + 3 * t;
                        double dx = cc[0] - p[0], dy = cc[1] - p[1], dz = cc[2] - p[2];
                        if ((dx * dx + dy * dy) + dz * dz < lim2) {
                            if (count < cap) { out_s[count] = k; out_t[count] = t; }
                            count++;
                        }
                    }
                }
            }
        }
        if (count <= cap) qsort(out_t + first, count - first, sizeof(i64), cmp_i64);
    }
    return count <= cap ? count : -count;
}

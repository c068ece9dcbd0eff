"""The tube decision's scores in compiled C: the same floats as ``Certifier._score`` + ``select``.

Issue 12, "Fast runs" (docs/simulation.md, "What the fast path does").  A supervised run asks
the tube ``inside_brs`` at every sample of its final approach; for one state the numpy path
(``Certifier._score_boxes``, ``_box_quantities``, ``select``) makes some 150 numpy calls on
arrays of a few hundred elements, and their call overhead is most of the query.  This kernel
does the same work in three C passes over the rows (one row per candidate), with numpy only
for the two libm functions (``np.arcsin``, ``np.cos``), so that every float is the one the
numpy path computes:

- every step is the same IEEE 754 double operation in the same order (the C spells the numpy
  expressions one by one; ``-ffp-contract=off``: no fused multiply-add, ``hybridverify.
  native_build``); ``sqrt`` is correctly rounded in both;
- the outward rounding is ``nextafter`` bit for bit, written as the int64 pattern step of
  ``intervals._step`` (``hybridverify/intervals.py``, "Rounding by bit steps"), with zeros,
  infinities and NaN set as ``np.nextafter`` gives them;
- ``np.minimum`` / ``np.maximum`` propagate NaN, and so do ``mn`` / ``mx`` here (C's fmin and
  fmax do not); the NaN clean-up of ``intervals._clean`` is the same test per element;
- the arcsines and cosines are numpy's own (the platform's libm is another implementation),
  computed on the same arguments;
- ``np.cumsum`` and ``np.minimum.accumulate`` / ``np.maximum.accumulate`` are sequential
  left-to-right loops, as here; ``np.round`` rounds half to even, as ``rint``.

``tests/reach/test_decide_kernel.py`` checks the margins against ``Certifier.evaluate`` bit for
bit on random states of every shipped spec, both semantics, with and without the hold, and
the decision against ``Tube.inside``.  Without a compiler (or ``HYBRIDVERIFY_NATIVE=0``)
:func:`decide_kernel` is None and ``Certifier.decide`` takes the numpy path.
"""

from __future__ import annotations

import ctypes
import threading

import numpy as np

from hybridverify.native_build import build_library, native_enabled
from hybridverify.reach.membership import Certifier, law_direction, model_bound_along
from hybridverify.reach.strategy import COS_PSI_CLIP

__all__ = ["DecideKernel", "decide_kernel"]

_SOURCE = r"""
#include <math.h>

typedef struct { double lo, hi; } I;

/* np.minimum / np.maximum: NaN in, NaN out */
static inline double mn(double a, double b) { return (a < b || a != a) ? a : b; }
static inline double mx(double a, double b) { return (a > b || a != a) ? a : b; }
/* nextafter(x, -inf) and nextafter(x, +inf), inline: a finite nonzero float's neighbour is
   the next int64 pattern (intervals._step, "Rounding by bit steps"); zeros, infinities and
   NaN as nextafter gives them */
static inline double dn(double x) {
    union { double d; long long i; } u;
    if (x != x || x == -INFINITY) return x;
    if (x == 0.0) return -4.9406564584124654e-324;
    u.d = x;
    u.i += (u.i < 0) ? 1 : -1;
    return u.d;
}
static inline double up(double x) {
    union { double d; long long i; } u;
    if (x != x || x == INFINITY) return x;
    if (x == 0.0) return 4.9406564584124654e-324;
    u.d = x;
    u.i += (u.i < 0) ? -1 : 1;
    return u.d;
}
static inline double sq(double x) { return x * x; }
static inline I mk(double l, double h) { I r; r.lo = l; r.hi = h; return r; }
static inline I clean(I a) {
    if (isnan(a.lo) || isnan(a.hi)) { a.lo = -INFINITY; a.hi = INFINITY; }
    return a;
}
static inline I add(I a, I b) { return clean(mk(dn(a.lo + b.lo), up(a.hi + b.hi))); }
static inline I sub(I a, I b) { return clean(mk(dn(a.lo - b.hi), up(a.hi - b.lo))); }
static inline I mul(I a, I b) {
    double p1 = a.lo * b.lo, p2 = a.lo * b.hi, p3 = a.hi * b.lo, p4 = a.hi * b.hi;
    double l = mn(mn(mn(p1, p2), p3), p4), h = mx(mx(p1, p2), mx(p3, p4));
    return clean(mk(dn(l), up(h)));
}
static inline I scale(double c, I a) {
    I r = (c >= 0) ? mk(dn(c * a.lo), up(c * a.hi)) : mk(dn(c * a.hi), up(c * a.lo));
    return (c == 0 || !isfinite(c)) ? clean(r) : r;
}
static inline I div_pos(I a, I b) {
    I r = clean(mk(dn(a.lo / (a.lo >= 0.0 ? b.hi : b.lo)), up(a.hi / (a.hi >= 0.0 ? b.lo : b.hi))));
    if (!(b.lo > 0.0)) { r.lo = -INFINITY; r.hi = INFINITY; }
    return r;
}
static inline I div_const(I a, double c) {
    if (c == 0 || !isfinite(c)) return mk(-INFINITY, INFINITY);
    return (c > 0) ? mk(dn(a.lo / c), up(a.hi / c)) : mk(dn(a.hi / c), up(a.lo / c));
}
static inline I square(I a) {
    double least = mx(mx(a.lo, -a.hi), 0.0), most = mx(-a.lo, a.hi);
    double l = least * least, h = most * most;
    return clean(mk((l > 0.0) ? dn(l) : 0.0, up(h)));
}
static inline I signed_square(I a) { return mk(dn(a.lo * fabs(a.lo)), up(a.hi * fabs(a.hi))); }
static inline double magnitude(I a) { return mx(fabs(a.lo), fabs(a.hi)); }
static inline I absolute(I a) {
    int pos = a.lo >= 0.0, neg = a.hi <= 0.0;
    return mk(pos ? a.lo : (neg ? -a.hi : 0.0), pos ? a.hi : (neg ? -a.lo : mx(-a.lo, a.hi)));
}
static inline double clip1(double x) { return mn(mx(x, -1.0), 1.0); }
static inline double widened(double x, double k, int direction) {
    double w = fabs(x) * k + 1e-300;
    return direction < 0 ? x - w : x + w;
}

/* dn and up of n floats (for the test against np.nextafter) */
void hv_steps(const double *x, long count, double *down, double *upw) {
    long i;
    for (i = 0; i < count; i++) { down[i] = dn(x[i]); upw[i] = up(x[i]); }
}

/* the constants, in this order (DecideKernel._params) */
enum { U, VCY, SIN_LIM, COS_CLIP, C, B, LIMIT, HEAD_LIM, H, BASE, BX, RHO, K, HOLD, HOLD_STEP,
       A, K3, DIST12, W2, ABS_B, NEG_C, NEG2C, NEG_A, WIDEN_K, NPAR };

/* pass 1: node and interval boxes (Certifier._score), the clipped sines of the box and node
   ends for np.arcsin: per row [box lo (M), box hi (M), node lo (M+1), node hi (M+1)] */
void hv_boxes(const double *P, long R, long M, long n, long p, const double *delta,
              const double *nom, const double *left, const double *right, const double *chord,
              double *nlo, double *nhi, double *blo, double *bhi, double *sines) {
    long r, j, i;
    for (r = 0; r < R; r++) {
        double *S = sines + r * (4 * M + 2);
        for (j = 0; j <= M; j++)
            for (i = 0; i < n; i++) {
                long a = (r * (M + 1) + j) * n + i;
                nlo[a] = nom[a] - delta[j * p + i];
                nhi[a] = nom[a] + delta[j * p + i];
            }
        for (j = 0; j < M; j++)
            for (i = 0; i < p; i++) {
                long a = (r * M + j) * p + i;
                blo[a] = mn(left[a], right[a]) - chord[a] - delta[(j + 1) * p + i];
                bhi[a] = mx(left[a], right[a]) + chord[a] + delta[(j + 1) * p + i];
            }
        for (j = 0; j < M; j++) {
            S[j] = clip1((blo[(r * M + j) * p + 1] - P[VCY]) / P[U]);
            S[M + j] = clip1((bhi[(r * M + j) * p + 1] - P[VCY]) / P[U]);
        }
        for (j = 0; j <= M; j++) {
            S[2 * M + j] = clip1((nlo[(r * (M + 1) + j) * n + 1] - P[VCY]) / P[U]);
            S[3 * M + 1 + j] = clip1((nhi[(r * (M + 1) + j) * n + 1] - P[VCY]) / P[U]);
        }
    }
}

/* pass 2: the arguments of np.cos in intervals.cos_within_pi: [max |psi| (M), min |psi| (M)] */
void hv_cos_args(long R, long M, const double *asines, double *args) {
    long r, j;
    for (r = 0; r < R; r++)
        for (j = 0; j < M; j++) {
            double plo = asines[r * (4 * M + 2) + j], phi = asines[r * (4 * M + 2) + M + j];
            args[r * 2 * M + j] = mx(-plo, phi);
            args[r * 2 * M + M + j] = mx(mx(plo, -phi), 0.0);
        }
}

/* the rudder rate bound of Certifier._rudder_rate on one box */
static double rudder_rate(const double *P, I sn, I cs, I Ucs, I r, I w, I xi3, I rate) {
    I v = add(w, scale(P[A], xi3));
    I tn = div_pos(sn, cs);
    I r2 = square(r);
    I R = div_pos(add(v, scale(P[U], mul(sn, r2))), Ucs);
    I tr = mul(tn, r);
    I g = add(scale(2.0, tr), add(scale(P[NEG2C], absolute(r)), mk(P[NEG_A], P[NEG_A])));
    I g0 = add(scale(2.0, tr), scale(P[NEG2C], absolute(r)));
    I nominal = add(add(div_pos(rate, Ucs), mul(r2, r)),
                    add(add(mul(R, tr), mul(g0, R)), scale(P[NEG_A], mul(tn, r2))));
    double coef3 = magnitude(sub(g, mk(P[K3], P[K3])));
    double dist = P[DIST12] + coef3 * P[W2];
    I d = div_pos(mk(-dist, dist), Ucs);
    return magnitude(add(nominal, d)) / P[ABS_B];
}

/* pass 3: Certifier._box_quantities, _score_boxes and select for each row (a candidate of
   the one state): margins[r].  work holds 9 M + 3 doubles. */
void hv_margins(const double *P, long R, long M, long n, long p, long order,
                const double *states, const double *nlo, const double *nhi, const double *blo,
                const double *bhi, const double *asines, const double *cosv, double tau,
                long by_semantics, double *work, double *margins) {
    long r, j;
    double h = P[H], rho = P[RHO], k = P[K];
    double *plo = work, *phi = work + M, *clo = work + 2 * M, *chi = work + 3 * M;
    double *slack = work + 4 * M, *xlo = work + 5 * M, *xhi = work + 6 * M + 1;
    double *at = work + 7 * M + 2, *latb = work + 8 * M + 3;
    for (r = 0; r < R; r++) {
        const double *s = states;   /* one state, every row a candidate of it */
        const double *A_ = asines + r * (4 * M + 2);
        double x0 = s[0], psi0 = s[2];
        double d0 = sqrt(s[0] * s[0] + s[1] * s[1] + k * (s[2] * s[2]));
        /* _box_quantities */
        for (j = 0; j < M; j++) {
            const double *lo = blo + (r * M + j) * p, *hi = bhi + (r * M + j) * p;
            I sn = mk((lo[1] - P[VCY]) / P[U], (hi[1] - P[VCY]) / P[U]);
            double amax, cl, ch, psi_slack, u_slack, sl;
            I cs, w, Ucs, u, rr = mk(0.0, 0.0);
            plo[j] = A_[j];
            phi[j] = A_[M + j];
            psi_slack = 1.0 - magnitude(sn) / P[SIN_LIM];
            amax = mx(-plo[j], phi[j]);
            cl = widened(cosv[r * 2 * M + j], P[WIDEN_K], -1);
            ch = widened(cosv[r * 2 * M + M + j], P[WIDEN_K], 1);
            if (!(amax <= M_PI)) { cl = -1.0; ch = 1.0; }
            cs = mk(mx(cl, P[COS_CLIP]), ch);
            clo[j] = cs.lo;
            chi[j] = cs.hi;
            w = mk(lo[order], hi[order]);
            Ucs = scale(P[U], cs);
            if (order == 3) {
                I t, q, f;
                rr = div_pos(mk(lo[2], hi[2]), Ucs);
                t = mul(div_pos(sn, cs), square(rr));
                q = scale(P[NEG_C], signed_square(rr));
                f = div_pos(w, Ucs);
                u = div_const(add(add(f, t), q), P[B]);
            } else {
                u = div_pos(w, Ucs);
            }
            u_slack = 1.0 - magnitude(u) / P[LIMIT];
            sl = mn(psi_slack, u_slack);
            if (P[HOLD] > 0.0)   /* the rates first, the hold slack below */
                latb[j] = rudder_rate(P, sn, cs, Ucs, rr, w, mk(lo[2], hi[2]),
                                      mk(lo[p - 1], hi[p - 1]));
            slack[j] = sl;
        }
        if (P[HOLD] > 0.0)
            for (j = 0; j < M; j++) {
                double prev = latb[j > 0 ? j - 1 : 0];
                double change = P[HOLD] * mx(prev, latb[j]);
                slack[j] = mn(slack[j], 1.0 - change / P[HOLD_STEP]);
            }
        for (j = 0; j < M; j++) {
            if (!isfinite(slack[j])) slack[j] = -1.0;
            if (!(fabs(psi0) < P[HEAD_LIM])) slack[j] = -1.0;
            if (j > 0) slack[j] = mn(slack[j - 1], slack[j]);     /* the prefix minimum */
        }
        /* along-track bounds at the nodes (step 4) */
        {
            double acc_lo = 0.0, acc_hi = 0.0;
            xlo[0] = x0 + 0.0;
            xhi[0] = x0 + 0.0;
            for (j = 0; j < M; j++) {
                double tlo = h * (P[U] * clo[j] + P[BASE] - P[BX]);
                double thi = h * (P[U] * chi[j] + P[BASE] + P[BX]);
                acc_lo = (j == 0) ? tlo : acc_lo + tlo;
                acc_hi = (j == 0) ? thi : acc_hi + thi;
                xlo[j + 1] = x0 + acc_lo;
                xhi[j + 1] = x0 + acc_hi;
            }
        }
        /* at, at_box and the lateral box terms */
        for (j = 0; j <= M; j++) {
            const double *lo = nlo + (r * (M + 1) + j) * n, *hi = nhi + (r * (M + 1) + j) * n;
            double lat = sq(magnitude(mk(lo[0], hi[0])))
                         + k * sq(magnitude(mk(A_[2 * M + j], A_[3 * M + 1 + j])));
            double x2 = sq(magnitude(mk(xlo[j], xhi[j])));
            double pre = (j == 0) ? 1.0 : slack[j - 1];
            at[j] = (j == 0) ? rho - d0 : mn(rho - sqrt(x2 + lat), rho * pre);
        }
        for (j = 0; j < M; j++) {
            const double *lo = blo + (r * M + j) * p, *hi = bhi + (r * M + j) * p;
            latb[j] = sq(magnitude(mk(lo[0], hi[0]))) + k * sq(magnitude(mk(plo[j], phi[j])));
        }
        {
            double margin;
            if (by_semantics) {
                /* BRS_by at budget j: the running maximum of at, or a certified crossing */
                long jj, mcross = M + 1, has = 0;
                double by;
                double t = tau < M * h ? tau : M * h;
                jj = (long)floor(t / h + 1e-9);
                if (jj < 0) jj = 0;
                if (jj > M) jj = M;
                for (j = 0; j <= M; j++)
                    if (xlo[j] >= 0.0) { mcross = j; has = 1; break; }
                if (!(x0 <= 0.0)) { has = 0; mcross = M + 1; }
                by = at[0];
                for (j = 1; j <= jj; j++) by = mx(by, at[j]);
                if (has && mcross >= 1 && jj >= mcross) {
                    double dcross = -INFINITY, pslack, sc;
                    for (j = 0; j < M && j < mcross; j++) {
                        double rlo = mn(xlo[j], xlo[j + 1]), rhi = mx(xhi[j], xhi[j + 1]);
                        if (rlo <= 0.0 && rhi >= 0.0) dcross = mx(dcross, latb[j]);
                    }
                    if (!isfinite(dcross)) dcross = INFINITY;
                    {
                        long q = mcross - 1;
                        if (q > M - 1) q = M - 1;
                        pslack = slack[q];
                    }
                    sc = mn(rho - sqrt(dcross), rho * pslack);
                    by = mx(by, sc);
                }
                margin = isfinite(by) ? by : -rho;
            } else {
                double q = tau / h;
                int on_node = fabs(q - rint(q)) < 1e-9;
                if (on_node) {
                    long jn = (long)rint(q);
                    if (jn < 0) jn = 0;
                    if (jn > M) jn = M;
                    margin = at[jn];
                } else {
                    long jb = (long)floor(q + 1e-9);
                    double x2b, rlo, rhi;
                    if (jb < 0) jb = 0;
                    if (jb > M - 1) jb = M - 1;
                    rlo = mn(xlo[jb], xlo[jb + 1]);
                    rhi = mx(xhi[jb], xhi[jb + 1]);
                    x2b = sq(magnitude(mk(rlo, rhi)));
                    margin = mn(rho - sqrt(x2b + latb[jb]), rho * slack[jb]);
                }
                if (tau > M * h + 1e-9) margin = -rho;
            }
            if (tau < 0) margin = -rho;
            margins[r] = margin;
        }
    }
}
"""


class DecideKernel:
    """The compiled scores of one certifier: ``margins(state, parts, tau, semantics)`` gives
    the margin of each candidate's row, the float ``Certifier.select(Certifier._score(...))``
    gives for it."""

    def __init__(self, lib: ctypes.CDLL, cert: Certifier) -> None:
        strategy, enc = cert.strategy, cert.enc
        m = strategy.model
        order = strategy.order
        self.order = order
        self.M = enc.count
        self.n = order
        self.p = enc.directions.shape[0]
        self.ns = 4 if order == 3 else 3
        hold = cert._hold is not None
        if hold:
            W = cert._chain_bound
            Dw = law_direction(strategy)
            dist12 = abs(Dw[0]) * W[0] + abs(Dw[1]) * W[1]   # numpy's order (_rudder_rate)
            k3, w2 = float(strategy.gains[2]), float(W[2])
        else:
            dist12, k3, w2 = 0.0, 0.0, 0.0
        a = m.a if order == 3 else 0.0
        c = m.c if order == 3 else 0.0
        params = [m.U, m.nominal[1], cert._sin_lim, COS_PSI_CLIP, c, m.b if order == 3 else 1.0,
                  m.control_limit, cert.heading_limit, enc.step, m.nominal[0] - m.u_rov,
                  model_bound_along(strategy), m.rho, m.k, cert._hold if hold else 0.0,
                  m.hold_rudder_step, a, k3, dist12, w2, abs(m.b) if order == 3 else 1.0,
                  -c, -2.0 * c, -a, 4.0 * np.finfo(float).eps]
        self._P = np.array([float(v) for v in params])
        self._delta = np.ascontiguousarray(enc.delta, dtype=float)
        M, n, p = self.M, self.n, self.p
        R = 1 + cert._nref
        self._bufs = {
            "states": np.zeros((1, self.ns)), "nom": np.zeros((R, M + 1, n)),
            "left": np.zeros((R, M, p)), "right": np.zeros((R, M, p)),
            "chord": np.zeros((R, M, p)), "nlo": np.zeros((R, M + 1, n)),
            "nhi": np.zeros((R, M + 1, n)), "blo": np.zeros((R, M, p)),
            "bhi": np.zeros((R, M, p)), "sines": np.zeros((R, 4 * M + 2)),
            "asines": np.zeros((R, 4 * M + 2)), "args": np.zeros((R, 2 * M)),
            "cosv": np.zeros((R, 2 * M)), "work": np.zeros(9 * M + 3), "margins": np.zeros(R)}
        self._views: dict[int, dict[str, np.ndarray]] = {}
        # one set of buffers, and ctypes releases the GIL during the C calls: a lock keeps
        # threads sharing a tube (a multi-threaded Dask worker) off each other's inputs
        self._lock = threading.Lock()
        ad = {k: v.ctypes.data for k, v in self._bufs.items()}
        P, dl = self._P.ctypes.data, self._delta.ctypes.data
        vp, lg, db = ctypes.c_void_p, ctypes.c_long, ctypes.c_double
        boxes, cos_args, margins = lib.hv_boxes, lib.hv_cos_args, lib.hv_margins
        boxes.argtypes = [vp, lg, lg, lg, lg] + [vp] * 10
        boxes.restype = None
        cos_args.argtypes = [lg, lg, vp, vp]
        cos_args.restype = None
        margins.argtypes = [vp, lg, lg, lg, lg, lg] + [vp] * 7 + [db, lg, vp, vp]
        margins.restype = None
        self._boxes = lambda R: boxes(P, R, M, n, p, dl, ad["nom"], ad["left"], ad["right"],
                                      ad["chord"], ad["nlo"], ad["nhi"], ad["blo"], ad["bhi"],
                                      ad["sines"])
        self._cos_args = lambda R: cos_args(R, M, ad["asines"], ad["args"])
        self._margins = lambda R, tau, by: margins(
            P, R, M, n, p, order, ad["states"], ad["nlo"], ad["nhi"], ad["blo"],
            ad["bhi"], ad["asines"], ad["cosv"], tau, by, ad["work"], ad["margins"])

    def margins(self, state: np.ndarray, parts: list, tau: float, semantics: str
                ) -> np.ndarray:
        """(R,) margins of R candidates' rows for one state (ns,) with its heading wrapped, at
        time left ``tau``.  ``parts``: (nom, left, right, chord) tuples of rows as
        ``Certifier._score`` takes them (its states the state repeated), in row order."""
        with self._lock:
            b = self._bufs
            R = 0
            for nom, left, right, chord in parts:
                r = nom.shape[0]
                np.copyto(b["nom"][R:R + r], nom)
                np.copyto(b["left"][R:R + r], left)
                np.copyto(b["right"][R:R + r], right)
                np.copyto(b["chord"][R:R + r], chord)
                R += r
            views = self._views.get(R)
            if views is None:
                views = self._views[R] = {k: v[:R] for k, v in b.items()
                                          if k not in ("work", "states")}
            np.copyto(b["states"][0], state)
            self._boxes(R)
            np.arcsin(views["sines"], out=views["asines"])
            self._cos_args(R)
            np.cos(views["args"], out=views["cosv"])
            self._margins(R, float(tau), 1 if semantics == "by" else 0)
            return views["margins"].copy()


_LIB: list = []


def library() -> ctypes.CDLL | None:
    """The compiled kernel library (built once per process), or None."""
    if not native_enabled():
        return None
    if not _LIB:
        _LIB.append(build_library("hv_decide_kernel", _SOURCE))
    return _LIB[0]


#: The Certifier methods whose floats the kernel spells (a certifier that overrides one, such
#: as the sway model's, scores otherwise and takes the numpy path).
SPELLED = ("_score", "_score_boxes", "_box_quantities", "select", "_nominal_feedback",
           "_nominal_references")

#: Probe states (x, y, psi, r) and budgets of the load-time self-test: inside, near the edge
#: and outside the built-in tubes.
_PROBES = np.array([[-1.0, 0.1, 0.05, 0.0], [-0.4, -0.25, -0.1, 0.02], [-2.0, 0.3, -0.2, 0.01],
                    [-3.0, -0.5, 0.3, -0.02], [-1.5, 0.6, 0.4, 0.05], [-0.1, 0.0, 0.0, 0.0]])


def _agrees(kernel: DecideKernel, cert: Certifier) -> bool:
    """The kernel's margins equal the numpy path's, bit for bit, on the probe states: a library
    that is stale, foreign or miscompiled (a cached ``.so`` is found by its name) is not used."""
    S = _PROBES[:, :kernel.ns].copy()
    C, N = 1 + cert._nref, len(S)
    stack = cert._stacked_nominals(S)
    by, at, atb = cert._score(np.tile(S, (C, 1)), *stack)
    zeros = tuple(np.zeros(v.shape, int) for v in (by, at, atb))
    horizon = cert.enc.count * cert.enc.step
    for semantics in ("by", "at"):
        for tau in (horizon, 0.5 * horizon):
            want, _ = cert.select((by, at, atb, zeros), np.full(C * N, tau), semantics)
            want = want.reshape(C, N).T
            for i in range(N):
                got = kernel.margins(S[i], [[a[i::N] for a in stack]], tau, semantics)
                if not np.array_equal(got, want[i], equal_nan=True):
                    return False
    return True


def decide_kernel(cert: Certifier) -> DecideKernel | None:
    """The compiled kernel for a certifier, or None (no compiler, ``HYBRIDVERIFY_NATIVE=0``, a
    build failure, a certifier that overrides a method the kernel spells, or a library whose
    margins differ from the numpy path's on the probes: the numpy path then decides)."""
    if any(getattr(type(cert), name) is not getattr(Certifier, name) for name in SPELLED):
        return None
    lib = library()
    if lib is None:
        return None
    kernel = DecideKernel(lib, cert)
    return kernel if _agrees(kernel, cert) else None

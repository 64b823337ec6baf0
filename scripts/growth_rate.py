#!/usr/bin/python3
"""Growth-rate spectrum of a stack of viscous layers under layer-parallel pure shear: linear
stability, one Fourier mode per wavenumber (derivation and verification: doc/growth-rate.md).

  growth_rate.py single --R R [--r r] --lam L1 L2 ... [--director frozen|advected|seeded|both|all]
                 [--walls none|free|noslip --depth D] [--json FILE|-] [--plot FILE.png]
  growth_rate.py stack --layers "h,eta,eta_s[,key=value...];..." --lam L1 L2 ...
                 [--bottom half|free|noslip] [--top half|free|noslip] [--matrix ETA] [...]

Shortening rate 1 along x (the layering), every layer's director along its normal y. The
growth rate q is the fold amplitude's rate with the kinematic thickening removed,
(dA/dt)/(A edot) - 1, as the fletcher scene measures it (v_y - y at the interfaces over A).
Director models:
  frozen    the director stays along y while the layers deflect (-director_fixed);
  advected  the director is the normal of the material lines and rotates with them, as in the
            fold runs: in the normal mode the lines are displaced by W(y)/q;
  seeded    not a normal mode: the instantaneous q of the state the fletcher and fold scenes
            start from (every interface and the layering displaced by the same A cos(kx)).
single: one layer of thickness 1, viscosity R, eta/eta_s = r, in matrix 1 (half-spaces, or
walls at D wavelengths from the layer centre as -fletcher_depth). stack: layers bottom to top,
each "h,eta,eta_s" plus optional kappa=K (bulk viscosity: compressible; the walls are then
fixed and these layers take up the thickening), t=T (couple stresses: internal layer thickness,
bending stiffness B = (eta - eta_s) t^2/3) and pen=P (penalty P/eta_s, default infinite: the
rotation equals the director spin). Wavelengths: single in units of H, stack in the stack's
units. Only numpy and scipy (Debian's /usr/bin/python3)."""
import argparse
import json
import math
import sys

import numpy as np
from scipy.linalg import eig, expm, null_space, solve_triangular
from scipy.optimize import brentq, minimize_scalar

INF = math.inf
MODELS = ("frozen", "advected", "seeded")
BOUNDARIES = ("half", "free", "noslip")


class InputError(ValueError):
    pass


class Layer:
    """h thickness, eta normal viscosity, eta_s layer-parallel shear viscosity, kappa bulk
    viscosity (inf: incompressible), t couple-stress thickness (0: none), pen P/eta_s;
    eta_background: the viscosity of the background stress (default eta; a power law's secant
    viscosity, while eta and eta_s are its tangent ones: `power_law`)."""

    def __init__(self, h, eta, eta_s=None, kappa=INF, t=0.0, pen=INF, eta_background=None):
        self.h, self.eta = float(h), float(eta)
        self.eta_s = self.eta if eta_s is None else float(eta_s)
        self.eta_background = self.eta if eta_background is None else float(eta_background)
        self.kappa, self.t, self.pen = float(kappa), float(t), float(pen)
        for name, v, ok in (("h", self.h, self.h > 0), ("eta", self.eta, self.eta > 0), ("eta_s", self.eta_s, self.eta_s > 0),
                            ("kappa", self.kappa, self.kappa > 0), ("t", self.t, self.t >= 0), ("pen", self.pen, self.pen > 0)):
            if math.isnan(v) or not ok or (math.isinf(v) and name not in ("kappa", "pen")):
                raise InputError(f"layer {name} must be {'>= 0' if name == 't' else 'positive'} and finite, got {v}")

    @property
    def compressible(self):
        return math.isfinite(self.kappa)

    @property
    def anisotropic(self):
        return self.eta_s != self.eta

    @property
    def B(self):  # bending stiffness of the couple-stress layer (theory §9)
        return (self.eta - self.eta_s) * self.t ** 2 / 3

    def same(self, o):
        return (self.eta, self.eta_s, self.kappa, self.t, self.pen, self.eta_background) == (o.eta, o.eta_s, o.kappa, o.t, o.pen, o.eta_background)

    def describe(self):
        s = f"{self.h:g},{self.eta:g},{self.eta_s:g}"
        if self.compressible:
            s += f",kappa={self.kappa:g}"
        if self.t > 0:
            s += f",t={self.t:g}" + (f",pen={self.pen:g}" if math.isfinite(self.pen) else "")
        return s


class Stack:
    """Layers bottom to top between two boundaries: 'half' (half-space of isotropic,
    incompressible viscosity `matrix`), 'free' (free-slip wall) or 'noslip' (no-slip wall)
    at the stack's outer faces. The walls move with the background pure shear, unless a layer is
    compressible: then both must be walls and they are fixed (the fold scene's box)."""

    def __init__(self, layers, bottom="half", top="half", matrix=1.0):
        self.layers, self.bottom, self.top, self.matrix = list(layers), bottom, top, float(matrix)
        if not self.layers:
            raise InputError("the stack has no layers")
        for b in (bottom, top):
            if b not in BOUNDARIES:
                raise InputError(f"boundary must be one of {', '.join(BOUNDARIES)}, got {b!r}")
        if not (self.matrix > 0 and math.isfinite(self.matrix)):
            raise InputError(f"matrix viscosity must be positive and finite, got {self.matrix}")
        self.compressible = any(lay.compressible for lay in self.layers)
        if self.compressible and "half" in (bottom, top):
            raise InputError("a stack with compressible layers needs walls at both ends (they are fixed, the compressible layers take up the thickening)")
        # The solvers walk `seq`: the layers with a zero-thickness placeholder for each
        # half-space, so that its contact with the stack is an interface like any other.
        hs = Layer(1.0, self.matrix)
        hs.h = 0.0
        self.seq = ([hs] if bottom == "half" else []) + self.layers + ([hs] if top == "half" else [])
        self.d = self._background()

    def _background(self):
        """Background vertical strain rate D_yy of each layer; D_xx = -1 in all of them. sigma_yy
        is the same in every layer; a compressible one has sigma_yy = kappa (d - 1) + 2 eta d."""
        if not self.compressible:
            return [1.0] * len(self.seq)
        inc = sum(lay.h for lay in self.layers if not lay.compressible)
        a = sum(lay.h / (lay.kappa + 2 * lay.eta) for lay in self.layers if lay.compressible)
        b = sum(lay.h * lay.kappa / (lay.kappa + 2 * lay.eta) for lay in self.layers if lay.compressible)
        sig = -(inc + b) / a  # fixed walls: sum h_i d_i = 0
        return [(sig + lay.kappa) / (lay.kappa + 2 * lay.eta) if lay.compressible else 1.0 for lay in self.seq]

    @property
    def height(self):
        return sum(lay.h for lay in self.layers)

    def interfaces(self):
        """Indices i of the interfaces between seq[i-1] and seq[i] that carry a material contrast."""
        return [i for i in range(1, len(self.seq)) if not self.seq[i].same(self.seq[i - 1])]

    def seq_top(self, i):
        """Height of the top of seq[i] above the stack's bottom face."""
        return sum(lay.h for lay in self.seq[:i + 1])

    def stiffest(self):
        """seq index of the stiffest layer (largest eta) of the stack proper."""
        off = 1 if self.bottom == "half" else 0
        return off + max(range(len(self.layers)), key=lambda i: self.layers[i].eta)


# ---------------------------------------------------------------------------------------------
# The layer ODE. Mode u = U(y) sin kx, v = W(y) cos kx, sigma'_xy = S sin kx, sigma'_yy = T cos kx,
# state X = (U, W, S/c, T/c) with c = k * (scale viscosity) so that all entries are O(1).
# Phi(y) cos kx is the vertical displacement of the material lines whose normal is the director.
# ---------------------------------------------------------------------------------------------

def _beff(lay, k):
    """Bending stiffness of the couple-stress layer seen by mode k with a finite penalty P:
    -B phi'' + 2P (W^n + phi) = 0 gives the antisymmetric stress B 2P/(B k^2 + 2P) k^2 W^n."""
    B = lay.B
    if B == 0:
        return 0.0
    P = lay.pen * lay.eta_s
    return B if math.isinf(P) else B * 2 * P / (B * k * k + 2 * P)


def _layer_ode(lay, d, k, c, phi_coef=0.0):
    """(M, f): X' = M X + f Phi in scaled variables. phi_coef != 0 folds Phi = phi_coef W
    into M (the advected normal mode, phi_coef = 1/(sigma - d))."""
    eta, es, kap = lay.eta, lay.eta_s, lay.kappa
    # Director rotation theta = k Phi (n = (sin theta, cos theta)) in the background D = (-1, d):
    # delta sigma_xy = -2 (eta - eta_s) theta (D_xx - D_yy) = 2 (eta - eta_s)(1 + d) k Phi.
    cphi = 2 * (eta - es) * (1 + d) * k
    bk = _beff(lay, k) * k ** 4  # T' = -k S + k Lambda, Lambda = B_eff k^3 (W + (1 + d) Phi)
    if math.isinf(kap):
        wu, wt, su, st = -k, 0.0, 4 * eta * k * k, k
    else:
        den = kap + 2 * eta
        wu, wt, su, st = -kap * k / den, 1 / den, 4 * eta * (kap + eta) * k * k / den, kap * k / den
    # Unscaled: U' = k W + S/eta_s - cphi/eta_s Phi; W' = wu U + wt T; S' = su U + st T; T' = -k S + bk (W + (1+d) Phi)
    M = np.array([[0, k, 1 / es, 0],
                  [wu, 0, 0, wt],
                  [su, 0, 0, st],
                  [0, bk, -k, 0]], dtype=float)
    f = np.array([-cphi / es, 0, 0, bk * (1 + d)])
    if phi_coef:
        M[:, 1] += f * phi_coef
    Dg = np.array([1, 1, c, c], dtype=float)
    return M * Dg[None, :] / Dg[:, None], f / Dg


def _jump(stack, i, k, c):
    """X_above - X_below at interface i per unit interface displacement A (scaled): velocity
    continuity of the displaced interface, [W] = -A [D_yy]; traction, [S] = -k A [sigma_xx]
    with sigma_xx - sigma_yy = -2 eta (1 + D_yy) of the background."""
    a, b = stack.seq[i - 1], stack.seq[i]
    da, db = stack.d[i - 1], stack.d[i]
    return np.array([0, -(db - da), 2 * k * (b.eta_background * (1 + db) - a.eta_background * (1 + da)) / c, 0])


def _halfspace_basis(stack, k, c, upper):
    """Orthonormal basis of the half-space solutions bounded away from the stack: the invariant
    subspace of M for the eigenvalue -k (upper) or +k (lower), double and defective, hence from
    the null space of (M -+ k)^2 rather than from eigenvectors."""
    M, _ = _layer_ode(Layer(1, stack.matrix), 1.0, k, c)
    Z = M + k * np.eye(4) if upper else M - k * np.eye(4)
    return null_space(Z @ Z / (np.abs(Z @ Z).max()), rcond=1e-9)


def _wall_rows(kind):
    return [1, 2] if kind == "free" else [0, 1]  # free slip: W = S = 0; no slip: U = W = 0


class _Shooter:
    """Orthonormalised shooting (Godunov): the subspace of solutions that satisfy the bottom
    conditions is carried upward as an orthonormal basis Q, re-orthonormalised after every
    sub-step of growth at most e^STEP, so the slowly growing solutions are never lost to the fast
    ones however large k h is. The triangular factors are kept for the back substitution."""
    STEP = 6.0

    def __init__(self, Y, keep):
        self.Q, self.keep, self.hist, self.marks = self._qr(Y)[0], keep, [], {}

    @staticmethod
    def _qr(Z):
        Q, R = np.linalg.qr(Z)
        s = np.sign(np.diag(R))
        s[s == 0] = 1
        return Q * s, R * s[:, None]  # positive diagonal: Q continuous in the parameters

    def apply(self, T, repeat=1):
        for i in range(repeat):
            Q, R = self._qr(T @ self.Q)
            done = np.abs(Q - self.Q).max() < 1e-15  # converged subspace: the rest repeat R
            self.Q = Q
            if self.keep:
                self.hist.append((R, repeat - i if done else 1))
            if done:
                break

    def propagate(self, M, h):
        rho = np.abs(np.linalg.eigvals(M)).max() * h
        n = max(1, int(math.ceil(rho / self.STEP)))
        self.apply(expm(M * (h / n)), n)

    def mark(self, name):
        self.marks[name] = (len(self.hist), self.Q.copy())

    def back(self, ctop):
        """Coefficients at every mark from those at the top: c_before = R^-1 c_after."""
        out, c, pos = {}, ctop, len(self.hist)
        for name, (at, Q) in sorted(self.marks.items(), key=lambda kv: -kv[1][0]):
            while pos > at:
                pos -= 1
                R, m = self.hist[pos]
                for _ in range(m):
                    c = solve_triangular(R, c)
            out[name] = Q @ c
        return out


def _segments(stack, probes):
    """(seq index, thickness, bottom height) of the pieces of stack.seq cut at the probe heights."""
    segs = []
    for i, lay in enumerate(stack.seq):
        y0, y1 = stack.seq_top(i) - lay.h, stack.seq_top(i)
        cuts = sorted(p for p in probes if y0 + 1e-12 * lay.h < p < y1 - 1e-12 * lay.h)
        edges = [y0] + cuts + [y1]
        for j in range(len(edges) - 1):
            segs.append((i, edges[j + 1] - edges[j], edges[j]))
    return segs


def _scale(stack):
    return max(stack.matrix, max(lay.eta for lay in stack.layers))


def _bottom_basis(stack, k, c, aug):
    n = 4 + aug
    if stack.bottom == "half":
        N = _halfspace_basis(stack, k, c, upper=False)
        Y = np.zeros((n, 2 + aug))
        Y[:4, :2] = N
    else:
        free = [j for j in range(4) if j not in _wall_rows(stack.bottom)]
        Y = np.zeros((n, 2 + aug))
        Y[free[0], 0] = Y[free[1], 1] = 1
    if aug:
        Y[4, 2] = 1
    return Y


def _walk(stack, k, sigma, model, phi=None, A=None, probes=(), keep=False):
    """Shoots through stack.seq. Normal mode (A is None): interfaces displaced by
    W_below/(sigma - d_below) and, advected, each layer's material lines by W/(sigma - d).
    Forced (A given): interface i displaced by A[i], layer j's material lines by phi[j]; the
    forcing rides on a fifth state component fixed at 1."""
    c = k * _scale(stack)
    aug = 0 if A is None else 1
    sh = _Shooter(_bottom_basis(stack, k, c, aug), keep=keep)
    amp = {} if A is None else dict(zip(stack.interfaces(), A))
    prev = None
    for i, h, y0 in _segments(stack, probes):
        lay, d = stack.seq[i], stack.d[i]
        if prev is not None and i == prev:
            sh.mark(("probe", y0))
        elif prev is not None:
            sh.mark(("below", i))
            g = _jump(stack, i, k, c)
            T = np.eye(4 + aug)
            if aug:
                T[:4, 4] = amp.get(i, 0.0) * g
            else:
                T[:, 1] += g / (sigma - stack.d[i - 1])
            sh.apply(T)
            sh.mark(("above", i))
        if h > 0:
            if aug:
                M, f = _layer_ode(lay, d, k, c)
                Ma = np.zeros((5, 5))
                Ma[:4, :4], Ma[:4, 4] = M, f * phi[i]
            else:
                Ma = _layer_ode(lay, d, k, c, 1 / (sigma - d) if model == "advected" else 0.0)[0]
            sh.propagate(Ma, h)
        prev = i
    return sh, c


def _top_matrix(stack, k, c, Q):
    """Top conditions on the carried basis: X in the upper half-space's bounded subspace, or
    the wall's two zero components."""
    if stack.top == "half":
        return np.hstack([Q[:4], -_halfspace_basis(stack, k, c, upper=True)])
    return Q[_wall_rows(stack.top)]


def solve_forced(stack, k, A, phi, probes=()):
    """The perturbation flow of a prescribed state: interface stack.interfaces()[n] displaced by
    A[n] cos kx, the material lines of seq[j] by phi[j] cos kx (the director their normal,
    0 = flat). Returns {('below', i) | ('above', i) | ('probe', y): X = (U, W, S, T)}."""
    sh, c = _walk(stack, k, None, None, phi, A, probes, keep=True)
    Q = sh.Q
    top = _top_matrix(stack, k, c, Q)
    Mat = np.vstack([top, np.concatenate([Q[4], np.zeros(top.shape[1] - 3)])])
    rhs = np.zeros(Mat.shape[0])
    rhs[-1] = 1
    ctop = np.linalg.solve(Mat, rhs)[:3]
    Dg = np.array([1, 1, c, c])
    return {key: X[:4] * Dg for key, X in sh.back(ctop).items()}


def frozen_modes(stack, k):
    """All normal modes of the frozen-director stack: sigma A = (diag(d_below) + G) A, where
    G_mn is W just below interface m for interface n displaced alone. Returns (q, vectors)
    sorted by decreasing real part; q = sigma - 1."""
    ifs = stack.interfaces()
    if not ifs:
        return np.array([]), np.zeros((0, 0))
    G = np.zeros((len(ifs), len(ifs)))
    zero = [0.0] * len(stack.seq)
    for j in range(len(ifs)):
        A = [0.0] * len(ifs)
        A[j] = 1.0
        X = solve_forced(stack, k, A, zero)
        G[:, j] = [X[("below", i)][1] for i in ifs]
    S = G + np.diag([stack.d[i - 1] for i in ifs])
    w, v = np.linalg.eig(S)
    order = np.argsort(-w.real)
    return w[order] - 1, v[:, order]


def secular(stack, k, q, model):
    """Determinant of the top conditions on the subspace of solutions that meet the bottom ones,
    for the normal mode of rate q (total sigma = 1 + q): zero at a mode. The basis is
    orthonormal with positive triangular factors, so the function is continuous in q."""
    sh, c = _walk(stack, k, 1 + q, model)
    return np.linalg.det(_top_matrix(stack, k, c, sh.Q))


def mode_shape(stack, k, q, model, ys):
    """W of the normal mode of rate q at heights ys (stack coordinates, strictly inside layers),
    scaled to W = 1 at the bottom interface of the stiffest layer (its top one on a wall); the null
    vector of the top conditions carried back. None for heights outside the stack."""
    sh, c = _walk(stack, k, 1 + q, model, probes=ys, keep=True)
    top = _top_matrix(stack, k, c, sh.Q)
    cn = np.linalg.svd(top)[2][-1]  # the right singular vector of the (near-)zero singular value
    X = sh.back(cn[:2])
    j = stack.stiffest()
    key = ("below", j) if ("below", j) in X else ("below", j + 1)  # a wall under the layer: its top
    ref = X[key][1] if key in X else 1.0
    return [X[("probe", y)][1] / ref if ("probe", y) in X else None for y in ys]


def mode_kind(stack, k, q, model):
    """'fold' if the stiffest layer's two interfaces move the same way in the normal mode of
    rate q, 'pinch' if they move apart (the fastest mode of a weak layer under shortening);
    None for a layer on a wall."""
    if q is None:
        return None
    j = stack.stiffest()
    sh, c = _walk(stack, k, 1 + q, model, keep=True)
    top = _top_matrix(stack, k, c, sh.Q)
    X = sh.back(np.linalg.svd(top)[2][-1][:2])
    if ("below", j) not in X or ("below", j + 1) not in X:
        return None  # the layer lies on a wall: one interface only
    return "fold" if X[("below", j)][1] * X[("below", j + 1)][1] > 0 else "pinch"


def _director_matters(stack):
    return any(lay.anisotropic or lay.B > 0 for lay in stack.layers)


def _phase(stack, k, q):
    """Total phase, sum of h * max |Im m| over the layers, of the oscillatory solutions of the
    advected layer equations at rate q: below q = 4 (eta/eta_s - 1) the layering buckles
    internally and the roots of the secular function come about once per pi of this phase."""
    c = k * _scale(stack)
    tot = 0.0
    for i, lay in enumerate(stack.seq):
        if lay.h > 0 and (lay.anisotropic or lay.B > 0):
            M = _layer_ode(lay, stack.d[i], k, c, 1 / (1 + q - stack.d[i]))[0]
            tot += lay.h * np.abs(np.linalg.eigvals(M).imag).max()
    return tot


def advected_rate(stack, k, q_frozen=None):
    """Largest growing (q > 0) root of the advected secular function: scanned downward from
    above every rate the stack can reach, in steps of at most 3% in q and pi/6 in the internal
    phase (so no pair of roots falls between two samples), then refined by Brent's method.
    None if there is no root with q > 0."""
    if q_frozen is None:
        q_frozen = frozen_modes(stack, k)[0][0].real
    if not _director_matters(stack):
        return q_frozen
    rmax = max(lay.eta / lay.eta_s for lay in stack.layers)
    # Internal buckling of the layering is bounded by 4 (eta/eta_s - 1) (doc/growth-rate.md).
    top = 4 * (max(q_frozen, 0) + 4 * max(rmax - 1, 0) + 1)
    f = lambda q: secular(stack, k, q, "advected")  # noqa: E731
    fhi = f(top)
    for big in (10 * top, 100 * top):  # nothing above: the secular function keeps its sign
        if np.sign(f(big)) != np.sign(fhi):
            raise RuntimeError(f"advected root above the scan range at k = {k}: widen the bound")
    q, ph = top, _phase(stack, k, top)
    while q > 1e-9 * top:
        lo = q / 1.03
        plo = _phase(stack, k, lo)
        while plo - ph > math.pi / 6 and q - lo > 1e-13 * q:
            lo = q - 0.5 * (q - lo)
            plo = _phase(stack, k, lo)
        flo = f(lo)
        if np.sign(flo) != np.sign(fhi):
            return brentq(f, lo, q, xtol=1e-14 * q, rtol=1e-14, maxiter=200)
        q, fhi, ph = lo, flo, plo
    return None


def seeded_rates(stack, k, probes=()):
    """The fletcher / fold scenes' first solve: every material interface and every layer's
    material lines displaced by the same A cos kx. Returns ({interface: q}, {probe y: q}) with
    q = W/A + D_yy - 1 (the dynamic rate, W/A in an incompressible stack)."""
    ifs = stack.interfaces()
    X = solve_forced(stack, k, [1.0] * len(ifs), [1.0] * len(stack.seq), probes)
    at = {i: X[("below", i)][1] + stack.d[i - 1] - 1 for i in ifs}
    pr = {}
    for y in probes:
        j = next(i for i in range(len(stack.seq)) if y <= stack.seq_top(i) + 1e-12 and stack.seq[i].h > 0)
        pr[y] = X[("probe", y)][1] + stack.d[j] - 1
    return at, pr


# ---------------------------------------------------------------------------------------------
# Independent method: Chebyshev collocation of the fourth-order equation for W per layer
# (incompressible, no couple stresses), a linear generalised eigenproblem A w = q B w solved by
# QZ. It shares nothing with the shooting above but the Layer data.
# ---------------------------------------------------------------------------------------------

def _cheb(N, order=4):
    """Chebyshev-Gauss-Lobatto points x_j = cos(pi j / N) and the differentiation matrices of
    orders 0..order, each built from the previous one by the off-diagonal recursion with the
    diagonal from the row sums (more accurate than matrix powers, whose round-off grows like N^2m)."""
    x = np.cos(np.pi * np.arange(N + 1) / N)
    # symmetric form of the differences: 2 sin((i+j)pi/2N) sin((j-i)pi/2N) = x_i - x_j
    i, j = np.meshgrid(np.arange(N + 1), np.arange(N + 1), indexing="ij")
    dx = 2 * np.sin((i + j) * np.pi / (2 * N)) * np.sin((j - i) * np.pi / (2 * N))
    np.fill_diagonal(dx, 1)
    cc = np.ones(N + 1)
    cc[0] = cc[-1] = 2
    cc *= (-1) ** np.arange(N + 1)
    C = np.outer(cc, 1 / cc)
    Ds = [np.eye(N + 1)]
    for m in range(1, order + 1):
        prev = Ds[-1]
        D = m * (C * np.diag(prev)[:, None] - prev) / dx
        np.fill_diagonal(D, 0)
        np.fill_diagonal(D, -D.sum(axis=1))
        Ds.append(D)
    return x, Ds


class _Collocation:
    """Chebyshev collocation of the incompressible stack in W alone (no couple stresses). With
    the director's material lines displaced by Phi(y), each layer obeys (from the vorticity of
    the momentum balance, derived afresh in doc/growth-rate.md)

        W'''' - (4r - 2) k^2 W'' + k^4 W = 4 (r - 1) k^2 (Phi'' + k^2 Phi),   r = eta/eta_s,

    with S = -eta_s (W'' + k^2 W)/k + 4 (eta - eta_s) k Phi, T = (4 eta - eta_s) W'
    - eta_s W'''/k^2 + 4 (eta - eta_s) Phi', W and W' continuous, [S] = 4 k [eta] A, [T] = 0.
    Every condition is kept as (velocity row, director row for Phi = W, director constant for
    Phi = 1, displacement row for A = W, displacement constant for A = 1), so the same rows make
    the eigenproblem (Phi = A = W/q, or Phi = 0) and the seeded problem (Phi = A = 1)."""

    def __init__(self, stack, k, N):
        if stack.compressible or any(lay.B > 0 for lay in stack.layers):
            raise InputError("collocation: incompressible stacks without couple stresses only")
        self.st, self.k, self.N, self.nn = stack, k, N, N + 1
        n = len(stack.layers)
        _, Dx = _cheb(N)
        self.Ds = [[Dm * (2 / lay.h) ** m for m, Dm in enumerate(Dx)] for lay in stack.layers]  # x = 1: layer top
        self.hs = {}
        size = n * self.nn
        for side in ("bottom", "top"):
            if getattr(stack, side) == "half":
                self.hs[side] = size
                size += 2
        self.size, self.rows = size, []

    def op(self, i, node, coeffs):
        r = np.zeros(self.size)
        r[i * self.nn:(i + 1) * self.nn] = sum(cf * self.Ds[i][j][node] for j, cf in enumerate(coeffs) if cf)
        return r

    def add(self, vel, dir_row=None, dir_const=0.0, disp_row=None, disp_const=0.0):
        z = np.zeros(self.size)
        self.rows.append((vel, z if dir_row is None else dir_row, dir_const, z if disp_row is None else disp_row, disp_const))

    def side(self, i, node):
        """(W derivative rows 0..3, S_vel, T_vel, S_dir, T_dir, S_dir constant, eta) of layer i at a node."""
        lay, k = self.st.layers[i], self.k
        e, es = lay.eta, lay.eta_s
        Wd = [self.op(i, node, [0] * j + [1]) for j in range(4)]
        return (Wd, -es * (Wd[2] + k * k * Wd[0]) / k, (4 * e - es) * Wd[1] - es * Wd[3] / k ** 2,
                4 * (e - es) * k * Wd[0], 4 * (e - es) * Wd[1], 4 * (e - es) * k, e)

    def halfspace_side(self, upper):
        """The same for a half-space, W = (a + b z) exp(-+k z), z = y - y_face: no director."""
        k, e, base = self.k, self.st.matrix, self.hs["top" if upper else "bottom"]
        s = -1 if upper else 1
        Wd = [np.zeros(self.size) for _ in range(4)]
        Wd[0][base] = 1
        Wd[1][base], Wd[1][base + 1] = s * k, 1
        Wd[2][base], Wd[2][base + 1] = k * k, 2 * s * k
        Wd[3][base], Wd[3][base + 1] = s * k ** 3, 3 * k * k
        z = np.zeros(self.size)
        return (Wd, -e * (Wd[2] + k * k * Wd[0]) / k, 3 * e * Wd[1] - e * Wd[3] / k ** 2, z, z, 0.0, e)

    def contact(self, lo, up):
        """W, W' continuous; [S] = 4 k [eta] A; [T] = 0 between the sides lo (below) and up."""
        self.add(up[0][0] - lo[0][0])
        self.add(up[0][1] - lo[0][1])
        jump = 4 * self.k * (up[6] - lo[6])
        self.add(up[1] - lo[1], up[3] - lo[3], up[5] - lo[5], jump * up[0][0], jump)
        self.add(up[2] - lo[2], up[4] - lo[4], 0.0)

    def wall(self, sd, kind):
        self.add(sd[0][0])
        if kind == "free":
            self.add(sd[1], sd[3], sd[5])  # S = 0
        else:
            self.add(sd[0][1])

    def build(self):
        st, k, N = self.st, self.k, self.N
        for i, lay in enumerate(st.layers):
            r = lay.eta / lay.eta_s
            a = 4 * (r - 1) * k * k
            for node in range(2, N - 1):
                self.add(self.op(i, node, [k ** 4, 0, -(4 * r - 2) * k ** 2, 0, 1]), -a * self.op(i, node, [k * k, 0, 1]), -a * k * k)
        n = len(st.layers)
        if st.bottom == "half":
            self.contact(self.halfspace_side(False), self.side(0, N))
        else:
            self.wall(self.side(0, N), st.bottom)
        if st.top == "half":
            self.contact(self.side(n - 1, 0), self.halfspace_side(True))
        else:
            self.wall(self.side(n - 1, 0), st.top)
        for i in range(1, n):
            self.contact(self.side(i - 1, 0), self.side(i, N))
        assert len(self.rows) == self.size, (len(self.rows), self.size)

    def eigen(self, model):
        """All finite q of vel W + dir Phi = disp A with A = W/q and Phi = W/q (advected) or 0
        (frozen): the rows with q become q vel W = (disp - dir) W, the others are constraints."""
        A, B = np.zeros((self.size, self.size)), np.zeros((self.size, self.size))
        for j, (vel, dr, _, pr, _) in enumerate(self.rows):
            d = dr if model == "advected" else 0 * dr
            if np.any(pr) or np.any(d):
                A[j], B[j] = pr - d, vel
            else:
                A[j] = vel
        s = np.maximum(np.abs(A).max(axis=1), np.abs(B).max(axis=1))  # rows differ by N^8 / h^4
        A, B = A / s[:, None], B / s[:, None]
        # Solve on the constraints' null space: removes the infinite eigenvalues QZ would
        # otherwise have to separate from the finite ones (they cost digits).
        con = np.abs(B).max(axis=1) == 0
        Z = null_space(A[con])
        w = eig(A[~con] @ Z, B[~con] @ Z, right=False)
        w = w[np.isfinite(w)]
        return w[np.argsort(-w.real)]

    def seeded(self):
        """W of the seeded state, Phi = A = 1: vel W = disp - dir."""
        M = np.array([row[0] for row in self.rows])
        rhs = np.array([row[4] - row[2] for row in self.rows])
        s = np.abs(M).max(axis=1)
        return np.linalg.solve(M / s[:, None], rhs / s)


def collocation_rates(stack, k, model, N=32):
    """All finite eigenvalues q (frozen or advected director), largest first, by collocation."""
    c = _Collocation(stack, k, N)
    c.build()
    return c.eigen(model)


def collocation_seeded(stack, k, N=32):
    """{seq interface index: q} of the seeded state by collocation."""
    c = _Collocation(stack, k, N)
    c.build()
    W = c.seeded()
    off = 1 if stack.bottom == "half" else 0
    out = {i + off: W[i * c.nn + N] for i in range(len(stack.layers)) if i > 0 or off}  # bottom node of layer i
    if stack.top == "half":
        out[len(stack.layers) + off] = W[(len(stack.layers) - 1) * c.nn]
    return {i: v for i, v in out.items() if i in stack.interfaces()}


# ---------------------------------------------------------------------------------------------
# Spectra
# ---------------------------------------------------------------------------------------------

def power_law(h, eta, n, eta_s=None):
    """A power-law layer (doc/theory.md §13) linearised about the background pure shear at its
    reference rate: the perturbation's normal mode sees the tangent viscosity eta/n, its shear
    mode eta_s (eta when isotropic), and the background stress is the secant one, 2 eta D."""
    return Layer(h, eta / n, eta if eta_s is None else eta_s, eta_background=eta)


def single_stack(R, r=1.0, walls="none", depth=1.0, lam=None):
    """The fletcher scene's single layer: thickness 1, viscosity R, eta/eta_s = r, matrix 1;
    walls at depth * lam from the layer centre (as -fletcher_depth) or half-spaces."""
    layer = Layer(1.0, R, R / r)
    if walls == "none":
        return Stack([layer], "half", "half", 1.0)
    D = depth * lam
    if D <= 0.5:
        raise InputError(f"--depth: the walls ({D:g} from the centre) must lie outside the layer")
    m = Layer(D - 0.5, 1.0)
    return Stack([m, layer, Layer(D - 0.5, 1.0)], walls, walls, 1.0)


def fold_stack(eta, eta_s, t=0.0, pen=INF, h=0.12, matrix=0.18, height=1.2, kappa=1.0):
    """The fold scene's box across its height (src/scenes/fold.cpp): the layer (material 2)
    centred, incompressible matrix 1 on each side, then the compressible matrix (viscosity 1,
    bulk viscosity kappa) to the fixed free-slip walls. The mid-line is at height / 2."""
    outer = (height - h - 2 * matrix) / 2
    if outer <= 0:
        raise InputError("fold_stack: the layers do not fit in the box")
    c, m = Layer(outer, 1.0, kappa=kappa), Layer(matrix, 1.0)
    return Stack([c, m, Layer(h, eta, eta_s, t=t, pen=pen), m, c], "free", "free")


def rate(stack, lam, model):
    """q at wavelength lam for a director model (seeded: mean over the interfaces of the
    stiffest layer, as the fletcher scene averages its two)."""
    k = 2 * math.pi / lam
    if model == "frozen":
        return frozen_modes(stack, k)[0][0].real
    if model == "advected":
        return advected_rate(stack, k)
    at, _ = seeded_rates(stack, k)
    j = stack.stiffest()
    vals = [at[i] for i in (j, j + 1) if i in at]
    return sum(vals) / len(vals)


def spectrum(make, lams, model):
    return [rate(make(lam), lam, model) for lam in lams]


def dominant(make, lams, qs, model):
    """Wavelength of the largest q: the best of the list refined between its neighbours; at an
    end of the list the maximum is not bracketed (reported as such)."""
    ok = [(lam, q) for lam, q in zip(lams, qs) if q is not None]
    if not ok:
        return {"lambda": None, "q": None, "bracketed": False}
    srt = sorted(ok)
    j = max(range(len(srt)), key=lambda i: srt[i][1])
    if j in (0, len(srt) - 1) or len(srt) < 3:
        return {"lambda": srt[j][0], "q": srt[j][1], "bracketed": False}
    lo, hi = srt[j - 1][0], srt[j + 1][0]
    res = minimize_scalar(lambda lg: -rate(make(math.exp(lg)), math.exp(lg), model), bounds=(math.log(lo), math.log(hi)),
                          method="bounded", options={"xatol": 1e-7})
    return {"lambda": math.exp(res.x), "q": -res.fun, "bracketed": True}


# ---------------------------------------------------------------------------------------------
# Command line
# ---------------------------------------------------------------------------------------------

class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, non-zero exit
        sys.stderr.write(f"growth_rate.py: error: {message}\n")
        sys.exit(2)


def _finite_float(s):
    try:
        v = float(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {s!r}")
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"not a finite number: {s!r}")
    return v


def parse_layers(text):
    layers = []
    for part in [p for p in text.split(";") if p.strip()]:
        fields = [f.strip() for f in part.split(",")]
        pos = [f for f in fields if "=" not in f]
        kw = dict(f.split("=", 1) for f in fields if "=" in f)
        if len(pos) not in (2, 3):
            raise InputError(f"layer {part!r}: expected h,eta,eta_s[,key=value...]")
        bad = set(kw) - {"kappa", "t", "pen"}
        if bad:
            raise InputError(f"layer {part!r}: unknown key {sorted(bad)[0]!r} (kappa, t, pen)")
        try:
            vals = [float(v) for v in pos]
            extra = {key: float(v) for key, v in kw.items()}
        except ValueError:
            raise InputError(f"layer {part!r}: not a number")
        if any(math.isnan(v) for v in vals + list(extra.values())):
            raise InputError(f"layer {part!r}: NaN")
        layers.append(Layer(*vals, **extra))
    if not layers:
        raise InputError("--layers: no layer given")
    return layers


def main(argv=None):
    ap = _Parser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True, parser_class=_Parser)
    common = _Parser(add_help=False)
    common.add_argument("--lam", type=_finite_float, nargs="+", required=True, help="wavelengths")
    common.add_argument("--director", default="both", choices=["frozen", "advected", "seeded", "both", "all"])
    common.add_argument("--json", metavar="FILE", help="write the results as JSON (- for stdout)")
    common.add_argument("--plot", metavar="FILE.png", help="plot q(lambda)")
    s1 = sub.add_parser("single", parents=[common], help="one layer in matrix 1 (the fletcher scene)")
    s1.add_argument("--R", type=_finite_float, required=True, help="eta / eta_matrix")
    s1.add_argument("--r", type=_finite_float, default=1.0, help="eta / eta_s (1: isotropic)")
    s1.add_argument("--walls", default="none", choices=["none", "free", "noslip"])
    s1.add_argument("--depth", type=_finite_float, default=1.0, help="walls at depth * lambda from the layer centre")
    s2 = sub.add_parser("stack", parents=[common], help="a stack of layers")
    s2.add_argument("--layers", required=True, help='"h,eta,eta_s[,kappa=K][,t=T][,pen=P];..." bottom to top')
    s2.add_argument("--bottom", default="half", choices=BOUNDARIES)
    s2.add_argument("--top", default="half", choices=BOUNDARIES)
    s2.add_argument("--matrix", type=_finite_float, default=1.0, help="viscosity of the half-spaces")
    a = ap.parse_args(argv)
    models = {"both": ["frozen", "advected"], "all": list(MODELS)}.get(a.director, [a.director])
    try:
        if any(lam <= 0 for lam in a.lam):
            raise InputError("--lam: wavelengths must be positive")
        if a.command == "single":
            if a.R <= 0 or a.r <= 0:
                raise InputError(f"--R and --r must be positive, got {a.R:g}, {a.r:g}")
            if a.depth <= 0:
                raise InputError(f"--depth must be positive, got {a.depth:g}")
            make = lambda lam: single_stack(a.R, a.r, a.walls, a.depth, lam)  # noqa: E731
            for lam in a.lam:
                make(lam)
            desc = {"R": a.R, "r": a.r, "walls": a.walls, "depth": a.depth, "lambda_unit": "H"}
        else:
            st = Stack(parse_layers(a.layers), a.bottom, a.top, a.matrix)
            make = lambda lam: st  # noqa: E731
            desc = {"layers": [lay.describe() for lay in st.layers], "bottom": a.bottom, "top": a.top, "matrix": a.matrix,
                    "background_Dyy": st.d}
    except InputError as e:
        ap.error(str(e))
    lams = list(a.lam)
    out = {"command": a.command, "setup": desc, "lambda": lams, "models": {}}
    for m in models:
        qs = spectrum(make, lams, m)
        out["models"][m] = {"q": qs, "dominant": dominant(make, lams, qs, m)}
        if m != "seeded":  # which mode is the fastest: fold or (weak layers) pinch
            out["models"][m]["mode"] = [mode_kind(make(lam), 2 * math.pi / lam, q, m) for lam, q in zip(lams, qs)]
    if a.json:
        text = json.dumps(out, indent=1)
        if a.json == "-":
            print(text)
        else:
            with open(a.json, "w") as f:
                f.write(text + "\n")
    if a.json != "-":
        print("lambda    " + " ".join(f"{m:>20s}" for m in models))
        for i, lam in enumerate(lams):
            cells = []
            for m in models:
                q = out["models"][m]["q"][i]
                kind = out["models"][m].get("mode", [""] * len(lams))[i] or ""
                cells.append(f"{'-':>20s}" if q is None else f"{q:14.8g} {kind:>5s}")
            print(f"{lam:<10.6g}" + " ".join(cells))
        for m in models:
            d = out["models"][m]["dominant"]
            if d["q"] is None:
                print(f"{m}: no growing mode")
            else:
                print(f"{m}: dominant lambda {d['lambda']:.6g}, q {d['q']:.6g}" + ("" if d["bracketed"] else " (at the end of the list: not bracketed)"))
    if a.plot:
        plot(out, a.plot)
    return 0


def plot(out, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    for m, res in out["models"].items():
        xs = [lam for lam, q in zip(out["lambda"], res["q"]) if q is not None]
        ys = [q for q in res["q"] if q is not None]
        ax.semilogx(xs, ys, "-o", ms=3, label=m)
        if res["dominant"]["bracketed"]:
            ax.plot(res["dominant"]["lambda"], res["dominant"]["q"], "k*")
    ax.set_xlabel("wavelength" + (" / H" if out["command"] == "single" else ""))
    ax.set_ylabel("q = (dA/dt)/(A edot) - 1")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


if __name__ == "__main__":
    sys.exit(main())

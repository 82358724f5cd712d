"""numba kernels of the banded LU with partial pivoting (internal; loaded on first use).

The unblocked algorithm of LAPACK's ``dgbtf2`` on the same band storage
(``A[i, j] = ab[2 kl + i - j, j]``, Fortran order so that a column's band is contiguous),
and ``dgbtrs``'s on the factors packed column by column (:func:`pack`); single-threaded:
a threaded BLAS on a loaded machine spends more time waiting than computing on matrices
this narrow. ``O(P kl^2)`` to factorise, ``O(P kl)`` per solve.
"""

import numpy as np

from ..core._numba import load_numba

nb = load_numba()

__all__ = [
    "band_storage", "gbtrf", "max_abs", "pack", "packed_solve", "fill_blocks",
    "small_solve", "reduce_rhs_t", "back_substitute", "reducible",
    "reduce_to_band",
]  # fmt: skip


@nb.njit(cache=True)
def band_storage(blocks, width, kl):
    # the band storage (3 kl + 1, P), Fortran order, of the block-banded matrix whose block
    # (i, i + o) is blocks[i, o + width] (n, 2 width + 1, B, B)
    n, nb_, B, _ = blocks.shape
    P = n * B
    abT = np.zeros((P, 3 * kl + 1))  # row c of abT is column c of the band storage
    for i in range(n):
        for oi in range(nb_):
            j = i + oi - width
            if j < 0 or j >= n:
                continue
            for b in range(B):  # a column of the block: a run of one row of abT
                c = j * B + b
                row = abT[c]
                for a in range(B):
                    row[2 * kl + i * B + a - c] = blocks[i, oi, a, b]
    return abT.T


@nb.njit(cache=True, error_model="numpy")
def gbtrf(ab, kl):
    # in place; returns (pivots, singular)
    P = ab.shape[1]
    kv = 2 * kl
    ipiv = np.empty(P, dtype=np.int64)
    singular = False
    ju = 0
    for j in range(P):
        km = min(kl, P - 1 - j)
        # the column's last nonzero below the diagonal: the rows beneath are exact zeros
        # (the band holds the blocks' structural zeros and their fill is local), so the
        # pivot search and the update stop there
        while km > 0 and ab[kv + km, j] == 0.0:
            km -= 1
        jp = 0
        best = abs(ab[kv, j])
        for t in range(1, km + 1):
            a = abs(ab[kv + t, j])
            if a > best:
                best = a
                jp = t
        ipiv[j] = j + jp
        if best == 0.0:
            singular = True
            continue
        ju = max(ju, min(j + kl + jp, P - 1))
        if jp != 0:
            for c in range(j, ju + 1):
                r1 = kv + j + jp - c
                r0 = kv + j - c
                tmp = ab[r1, c]
                ab[r1, c] = ab[r0, c]
                ab[r0, c] = tmp
        if km > 0:
            inv = 1.0 / ab[kv, j]
            mult = ab[kv + 1 : kv + 1 + km, j]  # slices: no negative-index checks in the
            for t in range(km):  # inner loops, which then vectorise
                mult[t] *= inv
            for c in range(j + 1, ju + 1):
                u = ab[kv + j - c, c]
                if u != 0.0:
                    base = kv + j - c
                    dst = ab[base + 1 : base + 1 + km, c]
                    for t in range(km):
                        dst[t] -= mult[t] * u
    return ipiv, singular


@nb.njit(cache=True)
def max_abs(a):
    # the largest |a_k| of a flat array, without numpy's temporary of |a| (a fresh array
    # the band's size: at n = 1e5 links its first touch alone took seconds here)
    best = 0.0
    for k in range(a.shape[0]):
        v = abs(a[k])
        if v > best:
            best = v
    return best


@nb.njit(cache=True)
def pack(flat, R, kl, floor):
    # the factors' nonzeros column by column (after the entries below ``floor`` - the
    # rounding noise of entries that are zero in exact arithmetic - are flushed) from the
    # band storage ``flat`` (its Fortran-order memory: entry (r, j) at j R + r,
    # R = 3 kl + 1) into two new arrays: L's run below each diagonal, to its last nonzero,
    # and U's above it, from its first; returns (L, offL, U, offU, diag): column j's L is
    # L[offL[j] : offL[j + 1]], its U U[offU[j] : offU[j + 1]]. A solve then streams
    # exactly these (two thirds of the band at n = 1000, 5 harmonics) from two contiguous
    # arrays: twice as fast as reading them out of the band's columns, or out of one array
    # holding both runs in turn; and the band is free again (scratch for the next one)
    P = flat.shape[0] // R
    kv = 2 * kl
    offL = np.zeros(P + 1, dtype=np.int64)
    offU = np.zeros(P + 1, dtype=np.int64)
    top = np.empty(P, dtype=np.int64)
    bottom = np.empty(P, dtype=np.int64)
    for j in range(P):
        base = j * R
        for r in range(kv + kl + 1):
            if r != kv and abs(flat[base + r]) < floor:  # never a pivot: a tiny one stays
                flat[base + r] = 0.0
        t = kv
        for r in range(kv):
            if flat[base + r] != 0.0:
                t = r
                break
        b = kv
        for r in range(kv + kl, kv, -1):
            if flat[base + r] != 0.0:
                b = r
                break
        top[j] = t
        bottom[j] = b
        offL[j + 1] = offL[j] + b - kv
        offU[j + 1] = offU[j] + kv - t
    L = np.empty(offL[P])
    U = np.empty(offU[P])
    diag = np.empty(P)
    for j in range(P):
        base = j * R
        L[offL[j] : offL[j + 1]] = flat[base + kv + 1 : base + bottom[j] + 1]
        U[offU[j] : offU[j + 1]] = flat[base + top[j] : base + kv]
        diag[j] = flat[base + kv]
    return L, offL, U, offU, diag


@nb.njit(cache=True, error_model="numpy")
def packed_solve(L, offL, U, offU, diag, ipiv, b):
    # solves in place for every row of b (k, P) with the factors of :func:`pack`: the
    # forward substitution down L's columns (with the row
    # interchanges), the backward one up U's, each column's run as a slice (no
    # negative-index checks: the loops vectorise)
    P = diag.shape[0]
    for col in range(b.shape[0]):
        x = b[col]
        for j in range(P - 1):
            p = ipiv[j]
            if p != j:
                tmp = x[p]
                x[p] = x[j]
                x[j] = tmp
            xj = x[j]
            if xj != 0.0:
                a = offL[j]
                m = offL[j + 1] - a
                c = L[a : a + m]
                xs = x[j + 1 : j + 1 + m]
                for t in range(m):
                    xs[t] -= c[t] * xj
        for j in range(P - 1, -1, -1):
            xj = x[j] / diag[j]
            x[j] = xj
            if xj != 0.0:
                a = offU[j]
                m = offU[j + 1] - a
                c = U[a : a + m]
                xs = x[j - m : j]
                for t in range(m):
                    xs[t] -= c[t] * xj


@nb.njit(cache=True)
def fill_blocks(d, live, kinds, H, omega, gS, row_scale, l_ref, width, first, blocks):
    # adds E_plus diag(d[i, part, v, o]) E G into the blocks (n, nc, 3, N, 3, N) for every
    # live (part, v, o): the AFT product's matrix in its Toeplitz-plus-Hankel form from the
    # samples' DFT (the quadrature (1/M) sum_t p_t e^{i (k - j) theta_t} is the discrete
    # Fourier coefficient p_{j-k} exactly: p cos k theta has the complex coefficients
    # (p_{j-k} + p_{j+k}) / 2, p sin k theta (p_{j-k} - p_{j+k}) / 2i), G the identity, the
    # rate or the acceleration (kinds 0, 1, 2; 3 the tension, 4 the velocity); row i of d
    # and blocks is link first + i of the chain (gS and row_scale are the whole chain's)
    n = d.shape[0]
    n_all = gS.shape[0]
    M = d.shape[4]
    N = 2 * H + 1
    cs = np.empty((2 * H + 1, M))
    sn = np.empty((2 * H + 1, M))
    for m in range(2 * H + 1):
        for t in range(M):
            a = 2.0 * np.pi * m * t / M
            cs[m, t] = np.cos(a) / M
            sn[m, t] = -np.sin(a) / M
    pr = np.empty(2 * H + 1)
    pi = np.empty(2 * H + 1)
    P = np.empty((N, N))
    Q = np.empty((N, N))
    for part in range(4):
        for v in range(d.shape[2]):
            for oi in range(d.shape[3]):
                if not live[part, v, oi]:
                    continue
                kind = kinds[v]
                for i in range(n):
                    for m in range(2 * H + 1):
                        re = 0.0
                        im = 0.0
                        for t in range(M):
                            x = d[i, part, v, oi, t]
                            re += x * cs[m, t]
                            im += x * sn[m, t]
                        pr[m] = re
                        pi[m] = im
                    for j in range(H + 1):
                        for k in range(H + 1):
                            dm = j - k
                            tr = pr[abs(dm)]
                            ti = pi[abs(dm)] if dm >= 0 else -pi[abs(dm)]
                            ur = pr[j + k]
                            ui = pi[j + k]
                            cr = 0.5 * (tr + ur)  # cos column k
                            ci = 0.5 * (ti + ui)
                            sr = 0.5 * (ti - ui)  # sin column k: -i (T - U) / 2
                            si = -0.5 * (tr - ur)
                            cc = 0 if k == 0 else 2 * k - 1
                            if j == 0:
                                P[0, cc] = cr
                                if k > 0:
                                    P[0, 2 * k] = sr
                            else:
                                P[2 * j - 1, cc] = 2.0 * cr
                                P[2 * j, cc] = -2.0 * ci
                                if k > 0:
                                    P[2 * j - 1, 2 * k] = 2.0 * sr
                                    P[2 * j, 2 * k] = -2.0 * si
                    # times G on the right
                    if kind == 1 or kind == 4:  # omega D
                        for r in range(N):
                            Q[r, 0] = 0.0
                            for k in range(1, H + 1):
                                Q[r, 2 * k] = k * omega * P[r, 2 * k - 1]
                                Q[r, 2 * k - 1] = -k * omega * P[r, 2 * k]
                    elif kind == 2:  # (omega D)^2
                        for r in range(N):
                            Q[r, 0] = 0.0
                            for k in range(1, H + 1):
                                f = -((k * omega) ** 2)
                                Q[r, 2 * k - 1] = f * P[r, 2 * k - 1]
                                Q[r, 2 * k] = f * P[r, 2 * k]
                    else:
                        for r in range(N):
                            for c in range(N):
                                Q[r, c] = P[r, c]
                    scale = 1.0
                    u = 0
                    if kind == 3:
                        jl = min(max(first + i + oi - width, 0), n_all - 1)
                        scale = gS[jl]
                        u = 1
                    elif kind == 4:
                        scale = l_ref
                        u = 2
                    rs = row_scale[first + i]
                    if part < 2:
                        for r in range(N):
                            for c in range(N):
                                blocks[i, oi, part, r, u, c] += Q[r, c] * scale * rs
                    elif part == 2:  # the X rows: the mean from the kinematics
                        for c in range(N):
                            blocks[i, oi, 2, 0, u, c] += Q[0, c] * scale / l_ref
                    else:  # the harmonics from f^x
                        for r in range(1, N):
                            for c in range(N):
                                blocks[i, oi, 2, r, u, c] -= Q[r, c] * scale * rs


@nb.njit(cache=True, error_model="numpy")
def _lu1(A, piv):
    # LU with partial pivoting of one small matrix A (m, m), in place; pivots into piv (m);
    # returns whether it was singular
    m = A.shape[0]
    singular = False
    for j in range(m):
        p = j
        best = abs(A[j, j])
        for r in range(j + 1, m):
            if abs(A[r, j]) > best:
                best = abs(A[r, j])
                p = r
        piv[j] = p
        if best == 0.0:
            singular = True
            continue
        if p != j:
            for c in range(m):
                tmp = A[j, c]
                A[j, c] = A[p, c]
                A[p, c] = tmp
        for r in range(j + 1, m):
            f = A[r, j] / A[j, j]
            A[r, j] = f
            for c in range(j + 1, m):
                A[r, c] -= f * A[j, c]
    return singular


@nb.njit(cache=True, error_model="numpy")
def _solve1(A, piv, y):
    # solves A y = (y's columns) in place with the LU of :func:`_lu1` (y (m, k))
    m = A.shape[0]
    k = y.shape[1]
    for j in range(m):
        p = piv[j]
        if p != j:
            for c in range(k):
                tmp = y[j, c]
                y[j, c] = y[p, c]
                y[p, c] = tmp
    for j in range(m):
        for r in range(j + 1, m):
            f = A[r, j]
            for c in range(k):
                y[r, c] -= f * y[j, c]
    for j in range(m - 1, -1, -1):  # row j less its later terms, along the rows
        yj = y[j]
        for b in range(j + 1, m):
            f = A[j, b]
            yb = y[b]
            for c in range(k):
                yj[c] -= f * yb[c]
        d = A[j, j]
        for c in range(k):
            yj[c] /= d


@nb.njit(cache=True, error_model="numpy")
def small_solve(LU, piv, x):
    # solves each LU[i] y = x[i] in place for every column of x[i] (x (n, m, k))
    for i in range(LU.shape[0]):
        _solve1(LU[i], piv[i], x[i])


@nb.njit(cache=True, error_model="numpy")
def reduce_rhs_t(AT, x, out, width):
    # out[i] -= sum_o AT[o, i].T @ x[i + o - width] (in place), AT (nc, n, q, p): each
    # product summed over q in order, along AT's rows, then subtracted
    nc, n, q, p = AT.shape
    acc = np.empty(p)
    for oi in range(nc):
        o = oi - width
        for i in range(max(0, -o), min(n, n - o)):
            for a in range(p):
                acc[a] = 0.0
            xs = x[i + o]
            A = AT[oi, i]
            for b in range(q):
                f = xs[b]
                row = A[b]
                for a in range(p):
                    acc[a] += row[a] * f
            dst = out[i]
            for a in range(p):
                dst[a] -= acc[a]


@nb.njit(cache=True, error_model="numpy")
def back_substitute(GT, E0q, E0x, q, g, r0, width):
    # the horizontal harmonics xh = g - sum_o G[o] q[i + o] (GT: G transposed) and the
    # means by a running sum
    nc, n, m, p = GT.shape
    xh = g.copy()
    reduce_rhs_t(GT, q, xh, width)
    x0 = np.empty(n)
    run = 0.0
    for i in range(n):
        s = r0[i]
        for oi in range(nc):
            j = i + oi - width
            if 0 <= j < n:
                for b in range(m):
                    s -= E0q[i, oi, b] * q[j, b]
                for b in range(p):
                    s -= E0x[i, oi, b] * xh[j, b]
        run += s
        x0[i] = run
    return xh, x0


@nb.njit(cache=True)
def reducible(blocks, width, N):
    # whether the blocks (n, nc, 3N, 3N) have the structure the reduction relies on: the
    # means X_0 only in the kinematic rows, with coefficients +1 (own) and -1 (the link
    # above), and the horizontal harmonics X_h only in their own link's diagonal block
    n, nc, B, _ = blocks.shape
    X0 = 2 * N
    for i in range(n):
        for oi in range(nc):
            blk = blocks[i, oi]
            for r in range(B):
                if r != X0 and blk[r, X0] != 0.0:
                    return False
            want = 1.0 if oi == width else (-1.0 if (oi == width - 1 and i > 0) else 0.0)
            if blk[X0, X0] != want:
                return False
            if oi != width:
                for r in range(X0 + 1, B):
                    for c in range(X0 + 1, B):
                        if blk[r, c] != 0.0:
                            return False
    return True


@nb.njit(cache=True, error_model="numpy")
def reduce_to_band(blocks, width, N, abT):
    # the Jacobian's blocks (n, nc, 3N, 3N), :func:`reducible`, with each link's horizontal
    # harmonics X_h eliminated (:mod:`pendula.nonlinear._reduced`) and the Schur
    # complement A - B G (G = D^-1 C, D each link's X_h block) written straight into the
    # reduced matrix's band storage (what ``assemble`` makes of a block-banded matrix).
    # One pass down the chain: link k + 1 is prepared (D factorised, G, B transposed)
    # before block row k is copied and updated, so that a link's blocks are read while
    # they are in the caches, once. Each product B G is a sum over the same terms in the
    # same order as a product per offset pair. The band storage is written into abT (P,
    # 3 kl + 1), its transpose (row c of abT is column c of the band storage). Returns
    # (ok, D's LU, its pivots, singular, G and B transposed); ok False where a product B G
    # falls outside the band
    n, nc, _, _ = blocks.shape
    w = width
    q = 2 * N
    m = N - 1
    X0 = 2 * N
    kl = (w + 1) * q - 1
    D = np.empty((n, m, m))
    Dpiv = np.empty((n, m), dtype=np.int64)
    BxT = np.empty((nc, n, m, q))  # B transposed: rows along the q unknowns
    GT = np.empty((nc, n, q, m))  # G transposed: rows along the X_h unknowns
    Gk = np.empty((m, q))  # one link's G, solved for
    live = np.zeros((nc, n), dtype=np.bool_)  # G[o, k] not zero (else its products are)
    abT[:, :] = 0.0
    prod = np.empty((q, q))
    for step in range(n + 1):
        k = step  # prepare link k
        if k < n:
            Dk = D[k]
            for r in range(m):
                for c in range(m):
                    Dk[r, c] = blocks[k, w, X0 + 1 + r, X0 + 1 + c]
            for oi in range(nc):
                Bk = BxT[oi, k]
                for r in range(q):
                    for c in range(m):
                        Bk[c, r] = blocks[k, oi, r, X0 + 1 + c]
            if _lu1(Dk, Dpiv[k]):
                return True, D, Dpiv, True, GT, BxT
            for oi in range(nc):
                for r in range(m):
                    for c in range(q):
                        Gk[r, c] = blocks[k, oi, X0 + 1 + r, c]
                _solve1(Dk, Dpiv[k], Gk)
                G_ = GT[oi, k]
                for r in range(m):
                    for c in range(q):
                        G_[c, r] = Gk[r, c]
                        if Gk[r, c] != 0.0:
                            live[oi, k] = True
        i = step - 1  # block row i: links up to i + 1 are prepared
        if i < 0:
            continue
        for oi in range(nc):
            j = i + oi - w
            if j < 0 or j >= n:
                continue
            for b in range(q):
                col = j * q + b
                row = abT[col]
                for a in range(q):
                    row[2 * kl + i * q + a - col] = blocks[i, oi, a, b]
        for o1 in range(nc):  # X of link kk = i + o1 - w, q of link j = kk + o2 - w
            kk = i + o1 - w
            if kk < 0 or kk >= n:
                continue
            Bik = BxT[o1, i]
            nonzero = False
            for r in range(m):
                for c in range(q):
                    if Bik[r, c] != 0.0:
                        nonzero = True
            if not nonzero:
                continue
            for o2 in range(nc):
                j = kk + o2 - w
                if j < 0 or j >= n or not live[o2, kk]:
                    continue
                G_ = GT[o2, kk]
                for c in range(q):  # prod[c] = column c of B G: sums over b in order
                    pc = prod[c]
                    for a in range(q):
                        pc[a] = 0.0
                    Gc = G_[c]
                    for b in range(m):
                        f = Gc[b]
                        bb = Bik[b]
                        for a in range(q):
                            pc[a] += bb[a] * f
                if abs(j - i) > w:  # outside the band: must vanish
                    for a in range(q):
                        for c in range(q):
                            if prod[a, c] != 0.0:
                                return False, D, Dpiv, False, GT, BxT
                    continue
                for c in range(q):
                    col = j * q + c
                    row = abT[col]
                    base = 2 * kl + i * q - col
                    pc = prod[c]
                    for a in range(q):
                        row[base + a] -= pc[a]
    return True, D, Dpiv, False, GT, BxT

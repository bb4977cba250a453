/* Unit tests of the 2-node 3D beam element and the point mass (src/elements/beam.c), against
   independent truth:
   - a randomly oriented element: exact symmetry, exactly six zero eigenvalues of Ke, K u = 0 for
     the rigid motions u = t + theta x (x - p) (nodal rotation theta), and the kinetic energy of
     rigid motions under Me against the integral over the beam of rho (A |u|^2 + theta_l . diag(Ip, Iy, Iz) theta_l)
     (closed forms rho A L, rho Ip L and rho A L^3/12 + rho I L);
   - cantilever statics (1 and 4 elements, hand-assembled, Euler-Bernoulli and Timoshenko, axis
     aligned and rotated): tip (and interior) deflections and rotations of beam theory for end
     forces along the local y, z and x axes and a torque;
   - frequencies of a 20-element cantilever and a free-free beam against the Euler-Bernoulli
     roots beta L, a simply supported Timoshenko beam against the closed-form Timoshenko
     frequency, rotation invariance of the full 3D spectrum, six zero modes free-free;
   - the point mass, and every error path with its message. */
#include <stdio.h>
#include <string.h>
#include <petscsys.h>
#include <petscblaslapack.h>
#include "cms_element.h"

/* Named relative tolerances */
static const PetscReal zero_rtol    = 1e-11; /* |lambda_i| / lambda_max, i < 6: rigid modes */
static const PetscReal nonzero_rtol = 1e-8;  /* lambda_6 / lambda_max: no spurious zero mode */
static const PetscReal rigid_tol    = 1e-13; /* |K u_rigid| / (lambda_max |u_rigid|) */
static const PetscReal mass_tol     = 1e-13; /* rigid-body kinetic energy vs the exact integral */
static const PetscReal static_tol   = 1e-10; /* nodal displacements vs beam theory (exact for these elements) */
static const PetscReal freq_tol     = 1e-4;  /* frequencies vs the analytic values (20-40 elements) */
static const PetscReal invar_tol    = 1e-9;  /* spectrum of the rotated vs the axis-aligned beam */
static const PetscReal richardson_tol = 1e-5; /* Richardson-extrapolated Timoshenko frequencies vs exact */

#include "cms_check.h"

/* deterministic xorshift64 in [lo, hi) */
static unsigned long long rng_state = 88172645463325252ULL;
static PetscReal          Rand(PetscReal lo, PetscReal hi)
{
  rng_state ^= rng_state << 13;
  rng_state ^= rng_state >> 7;
  rng_state ^= rng_state << 17;
  return lo + (hi - lo) * (PetscReal)(rng_state >> 11) / 9007199254740992.0;
}

static PetscReal Dot(const PetscReal a[3], const PetscReal b[3])
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
static void Cross(const PetscReal a[3], const PetscReal b[3], PetscReal c[3])
{
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}
static PetscReal Norm(PetscInt n, const PetscReal a[])
{
  PetscReal s = 0;
  for (PetscInt i = 0; i < n; i++) s += a[i] * a[i];
  return PetscSqrtReal(s);
}
static PetscReal Quadratic(PetscInt n, const PetscReal A[], const PetscReal u[])
{
  PetscReal s = 0;
  for (PetscInt i = 0; i < n; i++)
    for (PetscInt j = 0; j < n; j++) s += u[i] * A[i * n + j] * u[j];
  return s;
}
static PetscReal AsymRatio(PetscInt n, const PetscReal A[])
{
  PetscReal d = 0, m = 0;
  for (PetscInt i = 0; i < n; i++)
    for (PetscInt j = 0; j < n; j++) {
      d = PetscMax(d, PetscAbsReal(A[i * n + j] - A[j * n + i]));
      m = PetscMax(m, PetscAbsReal(A[i * n + j]));
    }
  return m > 0 ? d / m : d;
}

/* Local frame built independently of the kernel (Gram-Schmidt): ex along the axis, ey = the
   part of v normal to ex, ez = ex x ey */
static void Frame(const PetscReal p0[3], const PetscReal p1[3], const PetscReal v[3], PetscReal e[3][3], PetscReal *L)
{
  PetscReal d[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]}, vx, n;

  *L = Norm(3, d);
  for (PetscInt i = 0; i < 3; i++) e[0][i] = d[i] / *L;
  vx = Dot(v, e[0]);
  for (PetscInt i = 0; i < 3; i++) e[1][i] = v[i] - vx * e[0][i];
  n = Norm(3, e[1]);
  for (PetscInt i = 0; i < 3; i++) e[1][i] /= n;
  Cross(e[0], e[1], e[2]);
}

/* Random rotation matrix Q (columns of an orthonormalised random matrix, det +1) */
static void RandomRotation(PetscReal Q[3][3])
{
  PetscReal a[3], b[3], c[3], n;

  for (PetscInt i = 0; i < 3; i++) a[i] = Rand(-1, 1), b[i] = Rand(-1, 1);
  n = Norm(3, a);
  for (PetscInt i = 0; i < 3; i++) a[i] /= n;
  n = Dot(a, b);
  for (PetscInt i = 0; i < 3; i++) b[i] -= n * a[i];
  n = Norm(3, b);
  for (PetscInt i = 0; i < 3; i++) b[i] /= n;
  Cross(a, b, c);
  for (PetscInt i = 0; i < 3; i++) Q[i][0] = a[i], Q[i][1] = b[i], Q[i][2] = c[i];
}
static void Rotate(const PetscReal Q[3][3], const PetscReal a[3], PetscReal b[3])
{
  for (PetscInt i = 0; i < 3; i++) b[i] = Q[i][0] * a[0] + Q[i][1] * a[1] + Q[i][2] * a[2];
}

static PetscErrorCode Eigenvalues(PetscInt n, const PetscReal A[], PetscReal ev[])
{
  PetscReal   *a, *work;
  PetscBLASInt bn, lwork, info;

  PetscFunctionBeginUser;
  PetscCall(PetscBLASIntCast(n, &bn));
  PetscCall(PetscBLASIntCast(64 * n, &lwork));
  PetscCall(PetscMalloc2(n * n, &a, 64 * n, &work));
  PetscCall(PetscArraycpy(a, A, n * n));
  LAPACKsyev_("N", "U", &bn, a, &bn, ev, work, &lwork, &info);
  PetscCheck(info == 0, PETSC_COMM_SELF, PETSC_ERR_LIB, "dsyev failed: info %d", (int)info);
  PetscCall(PetscFree2(a, work));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Generalised eigenvalues K x = lambda M x (ascending), dsygv */
static PetscErrorCode GenEigenvalues(PetscInt n, const PetscReal K[], const PetscReal M[], PetscReal ev[])
{
  PetscReal   *a, *b, *work;
  PetscBLASInt bn, lwork, info, itype = 1;

  PetscFunctionBeginUser;
  PetscCall(PetscBLASIntCast(n, &bn));
  PetscCall(PetscBLASIntCast(64 * n, &lwork));
  PetscCall(PetscMalloc3(n * n, &a, n * n, &b, 64 * n, &work));
  PetscCall(PetscArraycpy(a, K, n * n));
  PetscCall(PetscArraycpy(b, M, n * n));
  LAPACKsygv_(&itype, "N", "U", &bn, a, &bn, b, &bn, ev, work, &lwork, &info);
  PetscCheck(info == 0, PETSC_COMM_SELF, PETSC_ERR_LIB, "dsygv failed: info %d", (int)info);
  PetscCall(PetscFree3(a, b, work));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Solve A x = b in place of b (dgesv on a copy of A) */
static PetscErrorCode Solve(PetscInt n, const PetscReal A[], PetscReal b[])
{
  PetscReal   *a;
  PetscBLASInt bn, one = 1, info, *piv;

  PetscFunctionBeginUser;
  PetscCall(PetscBLASIntCast(n, &bn));
  PetscCall(PetscMalloc2(n * n, &a, n, &piv));
  PetscCall(PetscArraycpy(a, A, n * n));
  LAPACKgesv_(&bn, &one, a, &bn, piv, b, &bn, &info);
  PetscCheck(info == 0, PETSC_COMM_SELF, PETSC_ERR_LIB, "dgesv failed: info %d", (int)info);
  PetscCall(PetscFree2(a, piv));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Dense assembly of a straight beam of nel equal elements from p0 to p1 (nodes 0..nel, 6 dofs
   each, n = 6 (nel + 1)); K and M (may be NULL) are n x n and overwritten */
static PetscErrorCode AssembleBeam(PetscInt nel, const PetscReal p0[3], const PetscReal p1[3], const CmsMaterial *mat, const CmsBeamSection *sec, PetscReal K[], PetscReal M[])
{
  const PetscInt n = 6 * (nel + 1);
  PetscReal      Ke[144], Me[144], x[6], L;

  PetscFunctionBeginUser;
  if (K) PetscCall(PetscArrayzero(K, n * n));
  if (M) PetscCall(PetscArrayzero(M, n * n));
  for (PetscInt e = 0; e < nel; e++) {
    for (PetscInt i = 0; i < 3; i++) {
      x[i]     = p0[i] + (p1[i] - p0[i]) * (PetscReal)e / (PetscReal)nel;
      x[3 + i] = p0[i] + (p1[i] - p0[i]) * (PetscReal)(e + 1) / (PetscReal)nel;
    }
    PetscCall(CmsElemBeamMatrices(x, mat, sec, K ? Ke : NULL, M ? Me : NULL, &L));
    for (PetscInt i = 0; i < 12; i++)
      for (PetscInt j = 0; j < 12; j++) {
        const PetscInt gi = 6 * e + i, gj = 6 * e + j;
        if (K) K[gi * n + gj] += Ke[i * 12 + j];
        if (M) M[gi * n + gj] += Me[i * 12 + j];
      }
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* B = A(idx, idx) */
static void Extract(PetscInt n, const PetscReal A[], PetscInt m, const PetscInt idx[], PetscReal B[])
{
  for (PetscInt i = 0; i < m; i++)
    for (PetscInt j = 0; j < m; j++) B[i * m + j] = A[idx[i] * n + idx[j]];
}

/* ---------------------------------------------------------------- single element */

static PetscErrorCode TestElement(const char *name, const CmsMaterial *mat, const CmsBeamSection *sec0)
{
  CmsBeamSection sec = *sec0;
  PetscReal      p0[3], p1[3], x[6], e[3][3], L, Lk, Ke[144], Me[144], K2[144], M2[144], ev[12], evm[12], lmax;
  PetscReal      max_rigid = 0, max_mass = 0;
  PetscInt       nzero    = 0;
  const PetscReal Ip       = sec.Iy + sec.Iz;

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < 3; i++) {
    p0[i]    = Rand(-2, 2);
    p1[i]    = p0[i] + Rand(-1.5, 1.5);
    sec.v[i] = Rand(-1, 1);
    x[i] = p0[i], x[3 + i] = p1[i];
  }
  Frame(p0, p1, sec.v, e, &L);
  PetscCall(CmsElemBeamMatrices(x, mat, &sec, Ke, Me, &Lk));
  CHECK(PetscAbsReal(Lk - L) <= 1e-15 * L, "%s: length %.17g, expected %.17g", name, (double)Lk, (double)L);
  CHECK(AsymRatio(12, Ke) == 0 && AsymRatio(12, Me) == 0, "%s: Ke/Me not exactly symmetric (%g, %g)", name, (double)AsymRatio(12, Ke), (double)AsymRatio(12, Me));
  /* Ke only and Me only give the same matrices */
  PetscCall(CmsElemBeamMatrices(x, mat, &sec, K2, NULL, NULL));
  PetscCall(CmsElemBeamMatrices(x, mat, &sec, NULL, M2, NULL));
  CHECK(memcmp(K2, Ke, sizeof(Ke)) == 0 && memcmp(M2, Me, sizeof(Me)) == 0, "%s: Ke/Me differ when computed alone", name);

  /* exactly six zero eigenvalues */
  PetscCall(Eigenvalues(12, Ke, ev));
  lmax = ev[11];
  for (PetscInt i = 0; i < 12; i++)
    if (PetscAbsReal(ev[i]) <= zero_rtol * lmax) nzero++;
  CHECK(nzero == 6 && ev[6] > nonzero_rtol * lmax, "%s: %" PetscInt_FMT " zero eigenvalues (lambda_5 %g, lambda_6 %g relative)", name, nzero, (double)(ev[5] / lmax), (double)(ev[6] / lmax));
  PetscCall(Eigenvalues(12, Me, evm));
  CHECK(evm[0] > 0, "%s: Me not positive definite (lambda_min %g)", name, (double)evm[0]);

  /* rigid motions u = t + theta x (x - p): the 6 unit ones about p = node 0, and random ones */
  for (PetscInt r = 0; r < 16; r++) {
    PetscReal t[3] = {0, 0, 0}, th[3] = {0, 0, 0}, p[3], u[12], Ku[12], T, Texact;

    if (r < 3) t[r] = 1.0;
    else if (r < 6) th[r - 3] = 1.0;
    else
      for (PetscInt i = 0; i < 3; i++) t[i] = Rand(-1, 1), th[i] = Rand(-1, 1);
    for (PetscInt i = 0; i < 3; i++) p[i] = r < 6 ? p0[i] : Rand(-3, 3);
    for (PetscInt a = 0; a < 2; a++) {
      PetscReal rel[3], w[3];
      for (PetscInt i = 0; i < 3; i++) rel[i] = x[3 * a + i] - p[i];
      Cross(th, rel, w);
      for (PetscInt i = 0; i < 3; i++) u[6 * a + i] = t[i] + w[i], u[6 * a + 3 + i] = th[i];
    }
    for (PetscInt i = 0; i < 12; i++) {
      Ku[i] = 0;
      for (PetscInt j = 0; j < 12; j++) Ku[i] += Ke[i * 12 + j] * u[j];
    }
    max_rigid = PetscMax(max_rigid, Norm(12, Ku) / (lmax * Norm(12, u)));
    /* kinetic energy (x2): int_0^L rho (A |u(s)|^2 + theta_l . diag(Ip, Iy, Iz) theta_l) ds,
       u(s) quadratic in s: Simpson's rule is exact */
    {
      PetscReal thl[3], rot, trans = 0;
      for (PetscInt k = 0; k < 3; k++) thl[k] = Dot(e[k], th);
      rot = Ip * thl[0] * thl[0] + sec.Iy * thl[1] * thl[1] + sec.Iz * thl[2] * thl[2];
      for (PetscInt q = 0; q < 3; q++) {
        const PetscReal s = 0.5 * q, wq = (q == 1 ? 4.0 : 1.0) / 6.0;
        PetscReal       rel[3], w[3], us[3];
        for (PetscInt i = 0; i < 3; i++) rel[i] = p0[i] + s * (p1[i] - p0[i]) - p[i];
        Cross(th, rel, w);
        for (PetscInt i = 0; i < 3; i++) us[i] = t[i] + w[i];
        trans += wq * Dot(us, us);
      }
      Texact = mat->rho * L * (sec.A * trans + rot);
    }
    T        = Quadratic(12, Me, u);
    max_mass = PetscMax(max_mass, PetscAbsReal(T - Texact) / Texact);
  }
  CHECK(max_rigid < rigid_tol, "%s: rigid residual %g", name, (double)max_rigid);
  CHECK(max_mass < mass_tol, "%s: rigid kinetic energy error %g", name, (double)max_mass);

  /* closed forms: translation rho A L, spin about the axis rho Ip L, rotation about a transverse
     local axis through the centre rho A L^3/12 + rho I L */
  {
    const PetscReal rho = mat->rho, ML = rho * sec.A * L;
    const PetscReal expect[5] = {ML, rho * Ip * L, ML * L * L / 12.0 + rho * sec.Iy * L, ML * L * L / 12.0 + rho * sec.Iz * L, ML};
    const char     *what[5]   = {"translation along axis", "spin about the axis", "rotation about local y", "rotation about local z", "translation along local y"};
    PetscReal       c[3];

    for (PetscInt i = 0; i < 3; i++) c[i] = 0.5 * (p0[i] + p1[i]);
    for (PetscInt r = 0; r < 5; r++) {
      PetscReal u[12], T, err;
      for (PetscInt a = 0; a < 2; a++) {
        PetscReal rel[3], w[3], th[3] = {0, 0, 0}, t[3] = {0, 0, 0};
        if (r == 0) for (PetscInt i = 0; i < 3; i++) t[i] = e[0][i];
        if (r == 4) for (PetscInt i = 0; i < 3; i++) t[i] = e[1][i];
        if (r >= 1 && r <= 3) for (PetscInt i = 0; i < 3; i++) th[i] = e[r - 1][i];
        for (PetscInt i = 0; i < 3; i++) rel[i] = x[3 * a + i] - c[i];
        Cross(th, rel, w);
        for (PetscInt i = 0; i < 3; i++) u[6 * a + i] = t[i] + w[i], u[6 * a + 3 + i] = th[i];
      }
      T   = Quadratic(12, Me, u);
      err = PetscAbsReal(T - expect[r]) / expect[r];
      CHECK(err < mass_tol, "%s: %s: u.M.u = %.15g, expected %.15g", name, what[r], (double)T, (double)expect[r]);
      max_mass = PetscMax(max_mass, err);
    }
  }
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "  %-22s L %.3f: 6 zero modes (lambda_5/lambda_max %.1e, lambda_6/lambda_max %.1e), rigid residual %.1e, rigid kinetic energy error %.1e\n", name, (double)L, (double)(PetscAbsReal(ev[5]) / lmax), (double)(ev[6] / lmax), (double)max_rigid, (double)max_mass));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* ---------------------------------------------------------------- cantilever statics */

/* Beam theory for a cantilever clamped at s = 0 with an end load at s = L, at the station s:
   translation u and rotation th (global vectors). Case 0/1: force P along ey/ez, 2: torque T
   about ex, 3: axial force P along ex, 4/5: bending moment M about ez/ey. */
static void CantileverExact(PetscInt c, PetscReal load, PetscReal s, PetscReal L, const PetscReal e[3][3], const CmsMaterial *mat, const CmsBeamSection *sec, PetscReal u[3], PetscReal th[3])
{
  const PetscReal E = mat->E, G = E / (2.0 * (1.0 + mat->nu));
  PetscReal       a = 0, b = 0, dir[3], axd[3];

  for (PetscInt i = 0; i < 3; i++) u[i] = th[i] = 0;
  switch (c) {
  case 0:
  case 1: {
    /* v(s) = P s^2 (3L - s)/(6 EI) + P s/(k G A), section rotation P (L s - s^2/2)/(EI) about ex x d */
    const PetscReal EI = E * (c == 0 ? sec->Iz : sec->Iy), k = c == 0 ? sec->ky : sec->kz;
    a = load * s * s * (3.0 * L - s) / (6.0 * EI) + (k > 0 ? load * s / (k * G * sec->A) : 0.0);
    b = load * (L * s - 0.5 * s * s) / EI;
    for (PetscInt i = 0; i < 3; i++) dir[i] = e[1 + c][i];
    Cross(e[0], dir, axd);
    for (PetscInt i = 0; i < 3; i++) u[i] = a * dir[i], th[i] = b * axd[i];
  } break;
  case 2:
    for (PetscInt i = 0; i < 3; i++) th[i] = load * s / (G * sec->J) * e[0][i];
    break;
  case 3:
    for (PetscInt i = 0; i < 3; i++) u[i] = load * s / (E * sec->A) * e[0][i];
    break;
  case 4:
  case 5: {
    /* rotation M s/(EI) about m, deflection M s^2/(2 EI) along m x ex */
    const PetscReal EI = E * (c == 4 ? sec->Iz : sec->Iy);
    for (PetscInt i = 0; i < 3; i++) dir[i] = e[c == 4 ? 2 : 1][i];
    Cross(dir, e[0], axd);
    for (PetscInt i = 0; i < 3; i++) th[i] = load * s / EI * dir[i], u[i] = load * s * s / (2.0 * EI) * axd[i];
  } break;
  }
}

static PetscErrorCode TestCantilever(const char *name, PetscInt nel, PetscBool rotated, const CmsMaterial *mat, const CmsBeamSection *sec0, PetscReal *max_err)
{
  static const char *case_name[6] = {"force y", "force z", "torque", "axial", "moment z", "moment y"};
  CmsBeamSection     sec = *sec0;
  const PetscInt     n = 6 * (nel + 1), nf = 6 * nel;
  const PetscReal    L = 2.5, load[6] = {3.0, -2.0, 5.0, 7.0, 4.0, -6.0};
  PetscReal          p0[3] = {0, 0, 0}, p1[3] = {L, 0, 0}, v[3] = {0.3, 1.0, 0.0}, e[3][3], Lc, *K, *Kf, *f;
  PetscInt          *idx;

  PetscFunctionBeginUser;
  if (rotated) {
    PetscReal Q[3][3], ex[3] = {L, 0, 0};
    RandomRotation(Q);
    Rotate(Q, ex, p1);
    Rotate(Q, (PetscReal[3]){0.3, 1.0, 0.0}, v);
    for (PetscInt i = 0; i < 3; i++) p0[i] = Rand(-1, 1), p1[i] += p0[i];
  }
  for (PetscInt i = 0; i < 3; i++) sec.v[i] = v[i];
  Frame(p0, p1, sec.v, e, &Lc);
  PetscCall(PetscMalloc4(n * n, &K, nf * nf, &Kf, nf, &f, nf, &idx));
  PetscCall(AssembleBeam(nel, p0, p1, mat, &sec, K, NULL));
  /* clamp node 0 */
  for (PetscInt i = 0; i < nf; i++) idx[i] = 6 + i;
  Extract(n, K, nf, idx, Kf);
  for (PetscInt c = 0; c < 6; c++) {
    PetscReal scale = 0, err = 0;

    PetscCall(PetscArrayzero(f, nf));
    for (PetscInt i = 0; i < 3; i++) {
      const PetscReal *d = c == 0 ? e[1] : c == 1 ? e[2] : c == 5 ? e[1] : c == 4 ? e[2] : e[0];
      f[nf - 6 + ((c == 2 || c >= 4) ? 3 : 0) + i] = load[c] * d[i];
    }
    PetscCall(Solve(nf, Kf, f));
    for (PetscInt a = 1; a <= nel; a++) {
      PetscReal u[3], th[3];
      CantileverExact(c, load[c], Lc * a / nel, Lc, e, mat, &sec, u, th);
      scale = PetscMax(scale, Norm(3, u) + Lc * Norm(3, th));
    }
    for (PetscInt a = 1; a <= nel; a++) {
      PetscReal u[3], th[3], du[3], dth[3];
      CantileverExact(c, load[c], Lc * a / nel, Lc, e, mat, &sec, u, th);
      for (PetscInt i = 0; i < 3; i++) du[i] = f[6 * (a - 1) + i] - u[i], dth[i] = f[6 * (a - 1) + 3 + i] - th[i];
      err = PetscMax(err, (Norm(3, du) + Lc * Norm(3, dth)) / scale);
    }
    CHECK(err < static_tol, "cantilever %s, %" PetscInt_FMT " element(s)%s, %s: nodal error %g", name, nel, rotated ? " rotated" : "", case_name[c], (double)err);
    *max_err = PetscMax(*max_err, err);
    if (c == 0 && nel == 1) {
      /* show the tip deflection itself */
      PetscReal u[3], th[3];
      CantileverExact(c, load[c], Lc, Lc, e, mat, &sec, u, th);
      PetscCall(PetscPrintf(PETSC_COMM_SELF, "  %-14s %s: tip force y: deflection %.12e (theory %.12e), rotation %.12e (theory %.12e)\n", name, rotated ? "rotated" : "aligned", (double)Dot(f + nf - 6, e[1]), (double)Dot(u, e[1]), (double)Dot(f + nf - 3, e[2]), (double)Dot(th, e[2])));
    }
  }
  PetscCall(PetscFree4(K, Kf, f, idx));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* ---------------------------------------------------------------- frequencies */

/* Generalised eigenvalues of the dofs comp[0], comp[1] (of 6) of nodes first..last of the
   assembled n x n pencil; ev has room for 2 (last - first + 1) values */
static PetscErrorCode PlaneEigenvalues(PetscInt n, const PetscReal K[], const PetscReal M[], const PetscInt comp[2], PetscInt first, PetscInt last, const PetscInt *drop_w, PetscInt ndrop, PetscReal ev[], PetscInt *m)
{
  PetscInt  *idx, cnt = 0;
  PetscReal *Ks, *Ms;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(2 * (last - first + 1), &idx));
  for (PetscInt a = first; a <= last; a++)
    for (PetscInt k = 0; k < 2; k++) {
      PetscBool dropped = PETSC_FALSE;
      for (PetscInt d = 0; d < ndrop; d++)
        if (k == 0 && drop_w[d] == a) dropped = PETSC_TRUE;
      if (!dropped) idx[cnt++] = 6 * a + comp[k];
    }
  PetscCall(PetscMalloc2(cnt * cnt, &Ks, cnt * cnt, &Ms));
  Extract(n, K, cnt, idx, Ks);
  Extract(n, M, cnt, idx, Ms);
  PetscCall(GenEigenvalues(cnt, Ks, Ms, ev));
  *m = cnt;
  PetscCall(PetscFree2(Ks, Ms));
  PetscCall(PetscFree(idx));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Simply supported square beam h = L/10 (k = 5/6), ne elements, x-y plane dofs (v fixed at both
   ends): the first three omega (rad/s), and the exact Timoshenko-beam values, the lower root of
   (rho A w^2 - k G A a^2)(rho I w^2 - E I a^2 - k G A) = (k G A a)^2, a = n pi / L */
static PetscErrorCode SimplySupportedTimoshenko(PetscInt ne, PetscReal w[3], PetscReal wex[3])
{
  const CmsMaterial    mat = {1.0, 0.3, 1.0};
  const PetscInt       nn = 6 * (ne + 1), drop[2] = {0, ne}, comp[2] = {1, 5};
  const PetscReal      h = 0.1, G = mat.E / (2.0 * (1.0 + mat.nu)), k = 5.0 / 6.0, p0[3] = {0, 0, 0}, p1[3] = {1, 0, 0};
  const CmsBeamSection th = {h * h, h * h * h * h / 12.0, h * h * h * h / 12.0, 0.1406 * h * h * h * h, k, k, {0, 1, 0}};
  PetscReal           *K, *M, *ev;
  PetscInt             m = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc3(nn * nn, &K, nn * nn, &M, nn, &ev));
  PetscCall(AssembleBeam(ne, p0, p1, &mat, &th, K, M));
  PetscCall(PlaneEigenvalues(nn, K, M, comp, 0, ne, drop, 2, ev, &m));
  for (PetscInt mode = 1; mode <= 3; mode++) {
    const PetscReal al = mode * PETSC_PI, kGA = k * G * th.A, EI = mat.E * th.Iz;
    const PetscReal qa = mat.rho * th.A * mat.rho * th.Iz, qb = -(mat.rho * th.A * (EI * al * al + kGA) + mat.rho * th.Iz * kGA * al * al), qc = kGA * EI * al * al * al * al;

    wex[mode - 1] = PetscSqrtReal(2.0 * qc / (-qb + PetscSqrtReal(qb * qb - 4.0 * qa * qc)));
    w[mode - 1]   = PetscSqrtReal(ev[mode - 1]);
  }
  PetscCall(PetscFree3(K, M, ev));
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode TestFrequencies(void)
{
  /* slender Euler-Bernoulli beam (r/L = 2e-4, 1e-4): rotary inertia lowers the third cantilever
     frequency by ~ (beta r)^2/2 ~ 1e-6 */
  const CmsMaterial    mat  = {1.0, 0.3, 1.0};
  const CmsBeamSection sl   = {1.0, 1e-8, 4e-8, 1e-8, 0.0, 0.0, {0, 1, 0}};
  const PetscReal      beta_cf[3] = {1.875104068711961, 4.694091132974175, 7.854757438237613};
  const PetscReal      beta_ff[2] = {4.730040744862704, 7.853204624095838};
  const PetscInt       nel = 20, n = 6 * (nel + 1);
  const PetscInt       plane[2][2] = {{1, 5}, {2, 4}}; /* (uy, rz): x-y plane, Iz; (uz, ry): x-z plane, Iy */
  const PetscReal      p0[3] = {0, 0, 0}, p1[3] = {1, 0, 0};
  PetscReal           *K, *M, *ev, max_cf = 0, max_ff = 0;
  PetscInt             m = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc3(n * n, &K, n * n, &M, n, &ev));
  PetscCall(AssembleBeam(nel, p0, p1, &mat, &sl, K, M));
  for (PetscInt pl = 0; pl < 2; pl++) {
    const PetscReal Ib = pl == 0 ? sl.Iz : sl.Iy, w0 = PetscSqrtReal(mat.E * Ib / (mat.rho * sl.A)); /* omega = (beta L)^2 w0 for L = 1, rad/s */

    /* cantilever: node 0 clamped */
    PetscCall(PlaneEigenvalues(n, K, M, plane[pl], 1, nel, NULL, 0, ev, &m));
    for (PetscInt k = 0; k < 3; k++) {
      const PetscReal w = PetscSqrtReal(ev[k]), wex = beta_cf[k] * beta_cf[k] * w0, err = PetscAbsReal(w - wex) / wex;
      CHECK(err < freq_tol, "cantilever plane %s mode %" PetscInt_FMT ": omega %.10g rad/s, Euler-Bernoulli %.10g (error %g)", pl ? "x-z" : "x-y", k + 1, (double)w, (double)wex, (double)err);
      max_cf = PetscMax(max_cf, err);
      PetscCall(PetscPrintf(PETSC_COMM_SELF, "  cantilever %s mode %" PetscInt_FMT ": beta L %.12f (exact %.12f), rel. frequency error %.2e\n", pl ? "x-z" : "x-y", k + 1, (double)PetscSqrtReal(w / w0), (double)beta_cf[k], (double)err));
    }
    /* free-free: two zero modes (translation, rotation), then the elastic ones */
    PetscCall(PlaneEigenvalues(n, K, M, plane[pl], 0, nel, NULL, 0, ev, &m));
    CHECK(PetscAbsReal(ev[0]) < zero_rtol * ev[m - 1] && PetscAbsReal(ev[1]) < zero_rtol * ev[m - 1] && ev[2] > nonzero_rtol * ev[m - 1], "free-free plane %s: zero modes %g %g, first elastic %g (relative)", pl ? "x-z" : "x-y", (double)(ev[0] / ev[m - 1]), (double)(ev[1] / ev[m - 1]), (double)(ev[2] / ev[m - 1]));
    for (PetscInt k = 0; k < 2; k++) {
      const PetscReal w = PetscSqrtReal(ev[2 + k]), wex = beta_ff[k] * beta_ff[k] * w0, err = PetscAbsReal(w - wex) / wex;
      CHECK(err < freq_tol, "free-free plane %s mode %" PetscInt_FMT ": omega %.10g rad/s, Euler-Bernoulli %.10g (error %g)", pl ? "x-z" : "x-y", k + 1, (double)w, (double)wex, (double)err);
      max_ff = PetscMax(max_ff, err);
      PetscCall(PetscPrintf(PETSC_COMM_SELF, "  free-free  %s mode %" PetscInt_FMT ": beta L %.12f (exact %.12f), rel. frequency error %.2e\n", pl ? "x-z" : "x-y", k + 1, (double)PetscSqrtReal(w / w0), (double)beta_ff[k], (double)err));
    }
  }
  PetscCall(PetscFree3(K, M, ev));

  /* Simply supported thick Timoshenko beam, 40 and 80 elements: the interdependent (static)
     shape functions cannot represent the linearly varying shear strain of a vibration mode, so
     the frequencies converge as h^2 (not h^4 as Euler-Bernoulli): check the observed order and
     the Richardson extrapolation (4 w_80 - w_40)/3 against the exact frequency */
  {
    PetscReal w40[3], w80[3], wex[3], max_r = 0;

    PetscCall(SimplySupportedTimoshenko(40, w40, wex));
    PetscCall(SimplySupportedTimoshenko(80, w80, wex));
    for (PetscInt k = 0; k < 3; k++) {
      const PetscReal e40 = (w40[k] - wex[k]) / wex[k], e80 = (w80[k] - wex[k]) / wex[k], order = PetscLog2Real(e40 / e80);
      const PetscReal er = PetscAbsReal((4.0 * w80[k] - w40[k]) / 3.0 - wex[k]) / wex[k];

      CHECK(er < richardson_tol && order > 1.8 && order < 2.2, "simply supported Timoshenko mode %" PetscInt_FMT ": errors %g (40 el.), %g (80 el.), order %g, extrapolated error %g", k + 1, (double)e40, (double)e80, (double)order, (double)er);
      max_r = PetscMax(max_r, er);
      PetscCall(PetscPrintf(PETSC_COMM_SELF, "  simply supported Timoshenko L/h = 10 mode %" PetscInt_FMT ": exact omega %.10f rad/s; rel. error %.2e (40 el.), %.2e (80 el.), order %.3f, Richardson %.1e\n", k + 1, (double)wex[k], (double)e40, (double)e80, (double)order, (double)er));
    }
  }

  /* Full 3D pencils: the spectrum of a cantilever is invariant under a rigid rotation of the
     beam (with its orientation vector), and the free-free beam has exactly 6 zero modes */
  {
    const PetscInt       ne = 10, nn = 6 * (ne + 1), nf = 6 * ne;
    const CmsBeamSection ts = {1e-2, 1e-5, 2e-5, 1.5e-5, 5.0 / 6.0, 0.7, {0.2, 1, 0.1}};
    CmsBeamSection       rs = ts;
    PetscReal            Q[3][3], q0[3], q1[3], *Kf, *Mf, *ev2, max_inv = 0;
    PetscInt            *idx, nzero = 0;

    RandomRotation(Q);
    Rotate(Q, p1, q1);
    Rotate(Q, ts.v, rs.v);
    for (PetscInt i = 0; i < 3; i++) q0[i] = Rand(-1, 1), q1[i] += q0[i];
    PetscCall(PetscMalloc4(nn * nn, &K, nn * nn, &M, nn, &ev, nn, &ev2));
    PetscCall(PetscMalloc3(nf * nf, &Kf, nf * nf, &Mf, nf, &idx));
    for (PetscInt i = 0; i < nf; i++) idx[i] = 6 + i;
    PetscCall(AssembleBeam(ne, p0, p1, &mat, &ts, K, M));
    Extract(nn, K, nf, idx, Kf);
    Extract(nn, M, nf, idx, Mf);
    PetscCall(GenEigenvalues(nf, Kf, Mf, ev));
    PetscCall(AssembleBeam(ne, q0, q1, &mat, &rs, K, M));
    Extract(nn, K, nf, idx, Kf);
    Extract(nn, M, nf, idx, Mf);
    PetscCall(GenEigenvalues(nf, Kf, Mf, ev2));
    for (PetscInt i = 0; i < nf; i++) max_inv = PetscMax(max_inv, PetscAbsReal(ev2[i] - ev[i]) / ev[i]);
    CHECK(max_inv < invar_tol, "rotated cantilever spectrum differs from the aligned one by %g", (double)max_inv);
    /* free-free, rotated */
    PetscCall(GenEigenvalues(nn, K, M, ev));
    for (PetscInt i = 0; i < nn; i++)
      if (PetscAbsReal(ev[i]) <= zero_rtol * ev[nn - 1]) nzero++;
    CHECK(nzero == 6 && ev[6] > nonzero_rtol * ev[nn - 1], "rotated free-free 3D beam: %" PetscInt_FMT " zero modes (lambda_5 %g, lambda_6 %g relative)", nzero, (double)(ev[5] / ev[nn - 1]), (double)(ev[6] / ev[nn - 1]));
    PetscCall(PetscPrintf(PETSC_COMM_SELF, "  full 3D, 10 elements: rotated vs aligned cantilever spectrum max rel. difference %.1e; free-free rotated: %" PetscInt_FMT " zero modes (|lambda_5|/lambda_max %.1e, lambda_6/lambda_max %.1e)\n", (double)max_inv, nzero, (double)(PetscAbsReal(ev[5]) / ev[nn - 1]), (double)(ev[6] / ev[nn - 1])));
    PetscCall(PetscFree4(K, M, ev, ev2));
    PetscCall(PetscFree3(Kf, Mf, idx));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* ---------------------------------------------------------------- point mass */

static PetscErrorCode TestPointMass(void)
{
  /* inertia tensor of a box a x b x c of mass m about its centre, rotated: Q diag Q^T */
  const PetscReal m = 2.5, a = 0.3, b = 0.5, c = 0.7;
  const PetscReal d[3] = {m * (b * b + c * c) / 12.0, m * (a * a + c * c) / 12.0, m * (a * a + b * b) / 12.0};
  PetscReal       Q[3][3], Iq[9], Me[36], err = 0;

  PetscFunctionBeginUser;
  RandomRotation(Q);
  for (PetscInt i = 0; i < 3; i++)
    for (PetscInt j = 0; j < 3; j++) {
      Iq[3 * i + j] = 0;
      for (PetscInt k = 0; k < 3; k++) Iq[3 * i + j] += Q[i][k] * d[k] * Q[j][k];
    }
  for (PetscInt i = 0; i < 3; i++)
    for (PetscInt j = i + 1; j < 3; j++) Iq[3 * j + i] = Iq[3 * i + j];
  PetscCall(CmsElemPointMass(m, Iq, NULL, Me));
  CHECK(AsymRatio(6, Me) == 0, "point mass: Me not symmetric");
  for (PetscInt i = 0; i < 6; i++)
    for (PetscInt j = 0; j < 6; j++) {
      const PetscReal expect = (i < 3 && j < 3) ? (i == j ? m : 0.0) : (i >= 3 && j >= 3) ? Iq[3 * (i - 3) + j - 3] : 0.0;
      err                    = PetscMax(err, PetscAbsReal(Me[6 * i + j] - expect));
    }
  CHECK(err == 0, "point mass: Me differs from blockdiag(m I3, inertia) by %g", (double)err);
  /* rigid rotation omega about the node: kinetic energy x2 = omega . inertia omega */
  {
    PetscReal u[6] = {0, 0, 0, 0.3, -0.8, 0.5}, Iw = 0;
    for (PetscInt i = 0; i < 3; i++)
      for (PetscInt j = 0; j < 3; j++) Iw += u[3 + i] * Iq[3 * i + j] * u[3 + j];
    CHECK(PetscAbsReal(Quadratic(6, Me, u) - Iw) <= 1e-15 * Iw, "point mass: rotational energy");
  }
  /* a rank-deficient (thin rod) tensor is admissible; NULL is no inertia */
  {
    const PetscReal rod[9] = {0, 0, 0, 0, 1, 0, 0, 0, 1};
    PetscCall(CmsElemPointMass(1.0, rod, NULL, Me));
    PetscCall(CmsElemPointMass(1.0, NULL, NULL, Me));
    CHECK(Me[21] == 0 && Me[0] == 1.0, "point mass: NULL inertia");
  }
  /* offset mass centre r: for every rigid motion q = (u, theta) of the node the kinetic energy
     x2 is m |u + theta x r|^2 + theta . I_c theta (the mass centre moves rigidly with the node) */
  {
    const PetscReal r[3] = {0.7, -0.4, 1.3};
    PetscReal       worst = 0, Mo[36];
    PetscCall(CmsElemPointMass(m, Iq, r, Mo));
    CHECK(AsymRatio(6, Mo) == 0, "offset point mass: Me not symmetric");
    for (PetscInt t = 0; t < 8; t++) {
      PetscReal q[6], v[3], e = 0;
      for (PetscInt k = 0; k < 6; k++) q[k] = PetscSinReal(1.0 + 3.1 * t + 1.7 * k);
      v[0] = q[0] + q[4] * r[2] - q[5] * r[1];
      v[1] = q[1] + q[5] * r[0] - q[3] * r[2];
      v[2] = q[2] + q[3] * r[1] - q[4] * r[0];
      for (PetscInt i = 0; i < 3; i++) {
        e += m * v[i] * v[i];
        for (PetscInt j = 0; j < 3; j++) e += q[3 + i] * Iq[3 * i + j] * q[3 + j];
      }
      worst = PetscMax(worst, PetscAbsReal(Quadratic(6, Mo, q) - e) / e);
    }
    CHECK(worst <= 1e-14, "offset point mass: kinetic energy of rigid motions off by %g (relative)", (double)worst);
    /* hand values, r = (1, 0, 0), m = 2, no inertia: u_y couples to theta_z (+m), u_z to theta_y
       (-m); the rotational block is m diag(0, 1, 1) */
    {
      const PetscReal r1[3] = {1, 0, 0};
      PetscCall(CmsElemPointMass(2.0, NULL, r1, Mo));
      CHECK(Mo[1 * 6 + 5] == 2.0 && Mo[5 * 6 + 1] == 2.0 && Mo[2 * 6 + 4] == -2.0 && Mo[4 * 6 + 2] == -2.0 && Mo[0 * 6 + 4] == 0 && Mo[0 * 6 + 5] == 0, "offset point mass: coupling terms");
      CHECK(Mo[3 * 6 + 3] == 0 && Mo[4 * 6 + 4] == 2.0 && Mo[5 * 6 + 5] == 2.0 && Mo[4 * 6 + 5] == 0, "offset point mass: parallel-axis terms");
    }
    PetscCall(PetscPrintf(PETSC_COMM_SELF, "  point mass with an offset centre: kinetic energy of rigid motions to %g, hand entries exact\n", (double)worst));
  }
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "  point mass: symmetric, blocks m I3 and the inertia tensor exact (max difference %g)\n", (double)err));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* ---------------------------------------------------------------- error paths */

static PetscErrorCode ExpectError(const char *what, PetscErrorCode ierr, const char *needle)
{
  const char *text;
  char       *specific = NULL;

  PetscFunctionBeginUser;
  CHECK(ierr == PETSC_ERR_USER_INPUT, "%s: error code %d, expected PETSC_ERR_USER_INPUT", what, (int)ierr);
  if (ierr) {
    PetscCall(PetscErrorMessage(ierr, &text, &specific));
    CHECK(specific && strstr(specific, needle), "%s: message \"%s\" lacks \"%s\"", what, specific ? specific : "", needle);
    PetscCall(PetscPrintf(PETSC_COMM_SELF, "  %-26s -> %s\n", what, specific ? specific : ""));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode TestErrors(void)
{
  const CmsMaterial    steel = {210e3, 0.3, 7.85e-9};
  const CmsBeamSection good  = {100.0, 800.0, 900.0, 1500.0, 0.85, 0.85, {0, 0, 1}};
  const PetscReal      x[6] = {0, 0, 0, 100, 0, 0}, x0[6] = {5, 5, 5, 5, 5, 5};
  CmsBeamSection       s;
  CmsMaterial          mt;
  PetscReal            K[144], M[144], Mp[36];
  PetscErrorCode       ierr;

  PetscFunctionBeginUser;
  PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
  ierr = CmsElemBeamMatrices(x0, &steel, &good, K, M, NULL);
  PetscCall(ExpectError("zero length", ierr, "zero-length beam element"));
  s      = good;
  s.v[0] = -3, s.v[2] = 0;
  ierr   = CmsElemBeamMatrices(x, &steel, &s, K, M, NULL);
  PetscCall(ExpectError("v parallel to the axis", ierr, "parallel to the element axis"));
  s.v[0] = 0;
  ierr   = CmsElemBeamMatrices(x, &steel, &s, K, NULL, NULL);
  PetscCall(ExpectError("v zero", ierr, "is zero or parallel"));
  for (PetscInt k = 0; k < 4; k++) {
    const char *what[4] = {"A <= 0", "Iy <= 0", "Iz <= 0", "J <= 0"};
    s                   = good;
    if (k == 0) s.A = 0;
    if (k == 1) s.Iy = -1;
    if (k == 2) s.Iz = 0;
    if (k == 3) s.J = -2;
    ierr = CmsElemBeamMatrices(x, &steel, &s, K, M, NULL);
    PetscCall(ExpectError(what[k], ierr, "must all be positive"));
  }
  s    = good;
  s.kz = -0.5;
  ierr = CmsElemBeamMatrices(x, &steel, &s, K, M, NULL);
  PetscCall(ExpectError("kz < 0", ierr, "shear correction factors"));
  mt   = steel;
  mt.E = 0;
  ierr = CmsElemBeamMatrices(x, &mt, &good, K, M, NULL);
  PetscCall(ExpectError("E = 0", ierr, "Young's modulus"));
  mt     = steel;
  mt.rho = -1;
  ierr   = CmsElemBeamMatrices(x, &mt, &good, NULL, M, NULL);
  PetscCall(ExpectError("rho < 0", ierr, "density"));
  mt    = steel;
  mt.nu = 0.5;
  ierr  = CmsElemBeamMatrices(x, &mt, &good, K, M, NULL);
  PetscCall(ExpectError("nu = 0.5", ierr, "Poisson ratio"));
  mt.nu = -1.0;
  ierr  = CmsElemBeamMatrices(x, &mt, &good, K, M, NULL);
  PetscCall(ExpectError("nu = -1", ierr, "Poisson ratio"));
  {
    const PetscReal Iq[9] = {2, 0.1, 0, 0.1, 3, 0, 0, 0, 4}, Ia[9] = {2, 0.1, 0, 0.2, 3, 0, 0, 0, 4}, In[9] = {1, 2, 0, 2, 1, 0, 0, 0, 1};
    ierr = CmsElemPointMass(-1.0, Iq, NULL, Mp);
    PetscCall(ExpectError("point mass m < 0", ierr, "must be non-negative"));
    ierr = CmsElemPointMass(1.0, Ia, NULL, Mp);
    PetscCall(ExpectError("inertia not symmetric", ierr, "not symmetric"));
    ierr = CmsElemPointMass(1.0, In, NULL, Mp);
    PetscCall(ExpectError("inertia indefinite", ierr, "not positive semi-definite"));
  }
  PetscCall(PetscPopErrorHandler());
  PetscFunctionReturn(PETSC_SUCCESS);
}

int main(int argc, char **argv)
{
  /* steel in N, mm, t, s */
  const CmsMaterial    steel = {210e3, 0.3, 7.85e-9};
  const CmsBeamSection eb    = {120.0, 900.0, 1600.0, 1800.0, 0.0, 0.0, {0, 1, 0}};
  const CmsBeamSection tim   = {120.0, 900.0, 1600.0, 1800.0, 0.85, 0.6, {0, 1, 0}};
  const CmsMaterial    unit  = {1.0, 0.25, 1.0};
  const CmsBeamSection thick = {0.04, 1.0e-4, 3.0e-4, 2.0e-4, 5.0 / 6.0, 5.0 / 6.0, {0, 1, 0}};
  PetscReal            err_eb = 0, err_tim = 0;

  PetscCall(PetscInitialize(&argc, &argv, NULL, "Unit tests of the beam element and the point mass.\n"));
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "single element, random orientation:\n"));
  PetscCall(TestElement("Euler-Bernoulli", &steel, &eb));
  PetscCall(TestElement("Timoshenko", &steel, &tim));
  PetscCall(TestElement("Timoshenko thick", &unit, &thick));
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "cantilever statics (1 and 4 elements; force y/z, torque, axial, moment z/y):\n"));
  for (PetscInt r = 0; r < 2; r++)
    for (PetscInt nel = 1; nel <= 4; nel += 3) {
      PetscCall(TestCantilever("Euler-Bernoulli", nel, (PetscBool)r, &steel, &eb, &err_eb));
      PetscCall(TestCantilever("Timoshenko", nel, (PetscBool)r, &steel, &tim, &err_tim));
      PetscCall(TestCantilever("Timoshenko", nel, (PetscBool)r, &unit, &thick, &err_tim));
    }
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "  max nodal error vs beam theory: Euler-Bernoulli %.1e, Timoshenko %.1e\n", (double)err_eb, (double)err_tim));
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "frequencies (Euler-Bernoulli slender beam, 20 elements; Timoshenko 40 and 80 elements):\n"));
  PetscCall(TestFrequencies());
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "point mass:\n"));
  PetscCall(TestPointMass());
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "error paths:\n"));
  PetscCall(TestErrors());
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "%s: %d failure(s)\n", nfail ? "FAILED" : "PASSED", nfail));
  PetscCall(PetscFinalize());
  return nfail ? 1 : 0;
}

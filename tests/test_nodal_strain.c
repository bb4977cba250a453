/* Unit tests of the strains and stresses at the nodes of the solid elements
   (src/elements/stress.c): the constant-strain patch test on distorted tet4, tet10, hex8, hex20
   and wedge6 elements (a linear displacement field u = A x + c gives eps = sym(A), with
   engineering shears, at every node: so does any average over the elements sharing a node), a
   rigid rotation gives zero strain, a quadratic field on affinely mapped quadratic elements gives
   the exact linear strain at the nodes, Hooke's law and the von Mises stress against closed
   forms (uniaxial stress, pure shear), the membrane and bending patch tests of the shell stresses
   (tri3, quad4) in a tilted plane, and the error paths. */
#include <petscsys.h>
#include "cms_element.h"

static const PetscReal patch_tol = 1e-12; /* |eps - sym(A)| / |A|: round-off of the Jacobian inverse */
static const PetscReal law_tol   = 1e-14;

#include "cms_check.h"

#define NEN CMS_ELEM_MAX_NODES

/* Node coordinates of an element of the type: the reference nodes mapped by an affine map
   (rotation, scaling, shear, translation) and then, with distort, every node moved by a
   pseudo-random amount of up to 8% of the element size (mid-edge nodes too: the element is
   curved and no longer affine, its Jacobian stays positive). */
static PetscErrorCode MakeElement(CmsElemType type, PetscBool distort, unsigned *seed, PetscReal x[])
{
  const PetscReal *xi;
  const PetscReal  F[3][3] = {
    {1.3,  0.2, -0.1},
    {-0.3, 0.9, 0.25},
    {0.1,  0.4, 1.1 }
  };
  const PetscReal t[3] = {0.7, -1.2, 3.4};
  PetscInt        nen  = CmsElemNumNodes(type);

  PetscFunctionBeginUser;
  PetscCall(CmsElemReferenceNodes(type, &xi));
  for (PetscInt a = 0; a < nen; a++)
    for (PetscInt i = 0; i < 3; i++) {
      x[3 * a + i] = t[i];
      for (PetscInt j = 0; j < 3; j++) x[3 * a + i] += F[i][j] * xi[3 * a + j];
      if (distort) {
        *seed        = *seed * 1103515245u + 12345u;
        x[3 * a + i] += 0.08 * (((*seed >> 8) % 2001) / 1000.0 - 1.0);
      }
    }
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode PatchTest(CmsElemType type, PetscBool distort, unsigned *seed)
{
  PetscReal x[3 * NEN], u[3 * NEN], eps[6 * NEN], A[3][3], c[3] = {1e-3, -2e-3, 5e-4}, exact[6], err = 0.0, amax = 0.0;
  PetscInt  nen = CmsElemNumNodes(type);

  PetscFunctionBeginUser;
  PetscCall(MakeElement(type, distort, seed, x));
  for (PetscInt i = 0; i < 3; i++)
    for (PetscInt j = 0; j < 3; j++) {
      *seed   = *seed * 1103515245u + 12345u;
      A[i][j] = 1e-3 * (((*seed >> 8) % 2001) / 1000.0 - 1.0);
      amax    = PetscMax(amax, PetscAbsReal(A[i][j]));
    }
  for (PetscInt a = 0; a < nen; a++)
    for (PetscInt i = 0; i < 3; i++) {
      u[3 * a + i] = c[i];
      for (PetscInt j = 0; j < 3; j++) u[3 * a + i] += A[i][j] * x[3 * a + j];
    }
  exact[0] = A[0][0];
  exact[1] = A[1][1];
  exact[2] = A[2][2];
  exact[3] = A[0][1] + A[1][0];
  exact[4] = A[1][2] + A[2][1];
  exact[5] = A[2][0] + A[0][2];
  PetscCall(CmsElemSolidNodalStrain(type, x, u, eps));
  for (PetscInt a = 0; a < nen; a++)
    for (PetscInt k = 0; k < 6; k++) err = PetscMax(err, PetscAbsReal(eps[6 * a + k] - exact[k]));
  CHECK(err <= patch_tol * amax, "%s (%s): constant-strain patch test: max |eps - sym(A)| = %g > %g", CmsElemTypeNames[type], distort ? "distorted" : "affine", (double)err, (double)(patch_tol * amax));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* A small rigid rotation u = w x (x - x0) has zero strain. */
static PetscErrorCode RigidRotation(CmsElemType type, unsigned *seed)
{
  PetscReal x[3 * NEN], u[3 * NEN], eps[6 * NEN], w[3] = {0.3, -0.2, 0.5}, err = 0.0;
  PetscInt  nen = CmsElemNumNodes(type);

  PetscFunctionBeginUser;
  PetscCall(MakeElement(type, PETSC_TRUE, seed, x));
  for (PetscInt a = 0; a < nen; a++) {
    const PetscReal *p = &x[3 * a];
    u[3 * a + 0]       = w[1] * p[2] - w[2] * p[1];
    u[3 * a + 1]       = w[2] * p[0] - w[0] * p[2];
    u[3 * a + 2]       = w[0] * p[1] - w[1] * p[0];
  }
  PetscCall(CmsElemSolidNodalStrain(type, x, u, eps));
  for (PetscInt k = 0; k < 6 * nen; k++) err = PetscMax(err, PetscAbsReal(eps[k]));
  CHECK(err <= patch_tol, "%s: rigid rotation: max |eps| = %g", CmsElemTypeNames[type], (double)err);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Quadratic elements on an affine map reproduce u = (x^2, x y, z^2 - y z): at node a the strain is
   (2x, x, 2z - y, y, -z, 0) exactly (gamma_xy = du/dy + dv/dx = 0 + y, gamma_yz = dv/dz + dw/dy = 0 - z,
   gamma_zx = dw/dx + du/dz = 0). */
static PetscErrorCode QuadraticField(CmsElemType type, unsigned *seed)
{
  PetscReal x[3 * NEN], u[3 * NEN], eps[6 * NEN], err = 0.0;
  PetscInt  nen = CmsElemNumNodes(type);

  PetscFunctionBeginUser;
  PetscCall(MakeElement(type, PETSC_FALSE, seed, x));
  for (PetscInt a = 0; a < nen; a++) {
    const PetscReal *p = &x[3 * a];
    u[3 * a + 0]       = p[0] * p[0];
    u[3 * a + 1]       = p[0] * p[1];
    u[3 * a + 2]       = p[2] * p[2] - p[1] * p[2];
  }
  PetscCall(CmsElemSolidNodalStrain(type, x, u, eps));
  for (PetscInt a = 0; a < nen; a++) {
    const PetscReal *p        = &x[3 * a];
    const PetscReal  exact[6] = {2 * p[0], p[0], 2 * p[2] - p[1], p[1], -p[2], 0.0};
    for (PetscInt k = 0; k < 6; k++) err = PetscMax(err, PetscAbsReal(eps[6 * a + k] - exact[k]));
  }
  CHECK(err <= 1e-12, "%s: quadratic field on an affine element: max |eps - exact| = %g", CmsElemTypeNames[type], (double)err);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Hooke's law and von Mises: uniaxial strain state of a uniaxial stress (eps_yy = eps_zz = -nu
   eps_xx) gives sigma_xx = E eps_xx and nothing else, von Mises |sigma_xx|; a pure engineering
   shear gamma gives tau = G gamma and von Mises sqrt(3) |tau|. */
static PetscErrorCode HookeVonMises(void)
{
  const CmsMaterial mat = {2.1e11, 0.3, 7850.0};
  const PetscReal   e   = 1e-4, G = mat.E / (2 * (1 + mat.nu));
  PetscReal         eps[6] = {e, -mat.nu * e, -mat.nu * e, 0, 0, 0}, sig[6], err = 0.0;

  PetscFunctionBeginUser;
  CmsElemStressFromStrain(&mat, eps, sig);
  err = PetscAbsReal(sig[0] - mat.E * e);
  for (PetscInt k = 1; k < 6; k++) err = PetscMax(err, PetscAbsReal(sig[k]));
  CHECK(err <= law_tol * mat.E * e, "uniaxial stress: sigma = (%g %g %g %g %g %g), expected (%g 0 ...)", (double)sig[0], (double)sig[1], (double)sig[2], (double)sig[3], (double)sig[4], (double)sig[5], (double)(mat.E * e));
  CHECK(PetscAbsReal(CmsElemVonMises(sig) - mat.E * e) <= law_tol * mat.E * e, "uniaxial von Mises %g, expected %g", (double)CmsElemVonMises(sig), (double)(mat.E * e));
  for (PetscInt k = 0; k < 6; k++) eps[k] = 0.0;
  eps[4] = 2e-4; /* gamma_yz */
  CmsElemStressFromStrain(&mat, eps, sig);
  CHECK(PetscAbsReal(sig[4] - G * 2e-4) <= law_tol * G * 2e-4 && sig[0] == 0.0 && sig[3] == 0.0, "pure shear: tau_yz = %g, expected %g", (double)sig[4], (double)(G * 2e-4));
  CHECK(PetscAbsReal(CmsElemVonMises(sig) - PetscSqrtReal(3.0) * G * 2e-4) <= law_tol * G * 2e-4, "pure shear von Mises %g, expected sqrt(3) tau = %g", (double)CmsElemVonMises(sig), (double)(PetscSqrtReal(3.0) * G * 2e-4));
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Shells: a flat tri3 and a flat, distorted quad4 in a tilted plane with a linear in-plane field
   (membrane strain e = sym(A), engineering shear) and w = (a x^2 + b y^2)/2 + c x y (curvature
   kappa = (-a, -b, -2c) of beta = -grad w): the plane-stress tensor C (e + z kappa) at z = -t/2,
   0, t/2 at every node, rotated to global axes (the patch tests of the membrane and of DKT/DKQ). */
static PetscErrorCode ShellPatch(CmsElemType type)
{
  const CmsMaterial mat = {7.0e10, 0.33, 2700.0};
  CmsShellSection   sec;
  /* plane axes: rows e1, e2, n of a rotation */
  const PetscReal c1 = PetscCosReal(0.4), s1 = PetscSinReal(0.4), c2 = PetscCosReal(-0.7), s2 = PetscSinReal(-0.7);
  const PetscReal R[3][3] = {
    {c2,       s2 * c1, s2 * s1},
    {-s2,      c2 * c1, c2 * s1},
    {0.0,      -s1,     c1     }
  };
  const PetscReal XY[4][2] = {{0.1, -0.2}, {1.3, 0.1}, {1.1, 0.9}, {-0.2, 0.7}}, x0[3] = {0.5, -1.0, 2.0};
  const PetscReal A[2][2] = {{2e-4, -1e-4}, {3e-4, -5e-5}}, a = 0.02, b = -0.01, cc = 0.015;
  PetscInt        nen = type == CMS_ELEM_TRI3 ? 3 : 4;
  PetscReal       x[12], u[24], S[4 * 3 * 6], err = 0.0, smax = 0.0, E2 = mat.E / (1 - mat.nu * mat.nu);

  PetscFunctionBeginUser;
  CmsShellSectionDefault(0.02, &sec);
  for (PetscInt n = 0; n < nen; n++) {
    const PetscReal X = XY[n][0], Y = XY[n][1];
    /* local translations and rotations: u, v linear, w quadratic, rx = dw/dy, ry = -dw/dx */
    const PetscReal ul[3] = {A[0][0] * X + A[0][1] * Y, A[1][0] * X + A[1][1] * Y, 0.5 * (a * X * X + b * Y * Y) + cc * X * Y};
    const PetscReal rl[3] = {b * Y + cc * X, -(a * X + cc * Y), 0.5 * (A[1][0] - A[0][1])};
    for (PetscInt i = 0; i < 3; i++) {
      x[3 * n + i] = x0[i] + R[0][i] * X + R[1][i] * Y;
      u[6 * n + i] = u[6 * n + 3 + i] = 0.0;
      for (PetscInt m = 0; m < 3; m++) {
        u[6 * n + i] += R[m][i] * ul[m];
        u[6 * n + 3 + i] += R[m][i] * rl[m];
      }
    }
  }
  PetscCall(CmsElemShellNodalStress(type, x, &mat, &sec, u, S));
  for (PetscInt f = 0; f < 3; f++) {
    const PetscReal z = 0.5 * (f - 1) * sec.t;
    const PetscReal e[3] = {A[0][0] - z * a, A[1][1] - z * b, A[0][1] + A[1][0] - 2 * z * cc};
    const PetscReal sl[3] = {E2 * (e[0] + mat.nu * e[1]), E2 * (e[1] + mat.nu * e[0]), E2 * 0.5 * (1 - mat.nu) * e[2]};
    const PetscReal Sl[3][3] = {{sl[0], sl[2], 0}, {sl[2], sl[1], 0}, {0, 0, 0}};
    PetscReal       G[3][3];
    for (PetscInt i = 0; i < 3; i++)
      for (PetscInt j = 0; j < 3; j++) {
        G[i][j] = 0.0;
        for (PetscInt m = 0; m < 3; m++)
          for (PetscInt n = 0; n < 3; n++) G[i][j] += R[m][i] * Sl[m][n] * R[n][j];
        smax = PetscMax(smax, PetscAbsReal(G[i][j]));
      }
    for (PetscInt n = 0; n < nen; n++) {
      const PetscReal *Sg = &S[(n * 3 + f) * 6], ref[6] = {G[0][0], G[1][1], G[2][2], G[0][1], G[1][2], G[2][0]};
      for (PetscInt k = 0; k < 6; k++) err = PetscMax(err, PetscAbsReal(Sg[k] - ref[k]));
    }
  }
  CHECK(err <= 1e-10 * smax, "%s shell: constant membrane strain and curvature: max |sigma - exact| = %g (max |sigma| %g)", CmsElemTypeNames[type], (double)err, (double)smax);
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscErrorCode ErrorPaths(void)
{
  PetscReal      x[3 * NEN] = {0}, G[NEN * NEN * 3];
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
  ierr = CmsElemSolidNodalGradients(CMS_ELEM_HEX8, x, G); /* every node at the origin */
  CHECK(ierr == PETSC_ERR_USER_INPUT, "degenerate hex8: error %d, expected PETSC_ERR_USER_INPUT", (int)ierr);
  ierr = CmsElemSolidNodalGradients(CMS_ELEM_BEAM2, x, G);
  CHECK(ierr == PETSC_ERR_ARG_OUTOFRANGE, "beam2 is not a solid: error %d", (int)ierr);
  PetscCall(PetscPopErrorHandler());
  PetscFunctionReturn(PETSC_SUCCESS);
}

int main(int argc, char **argv)
{
  unsigned seed = 2024u;

  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  for (PetscInt t = CMS_ELEM_TET4; t <= CMS_ELEM_WEDGE6; t++) {
    for (PetscInt k = 0; k < 5; k++) PetscCall(PatchTest((CmsElemType)t, PETSC_TRUE, &seed));
    PetscCall(PatchTest((CmsElemType)t, PETSC_FALSE, &seed));
    PetscCall(RigidRotation((CmsElemType)t, &seed));
  }
  PetscCall(QuadraticField(CMS_ELEM_TET10, &seed));
  PetscCall(QuadraticField(CMS_ELEM_HEX20, &seed));
  PetscCall(HookeVonMises());
  PetscCall(ShellPatch(CMS_ELEM_TRI3));
  PetscCall(ShellPatch(CMS_ELEM_QUAD4));
  PetscCall(ErrorPaths());
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "%s: %d failure(s)\n", nfail ? "FAILED" : "passed", nfail));
  PetscCall(PetscFinalize());
  return nfail ? 1 : 0;
}

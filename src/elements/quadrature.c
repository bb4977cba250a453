/* Quadrature rules on the reference line, triangle, tetrahedron, hexahedron and wedge.
   Closed forms are evaluated in double precision (sqrt) instead of truncated decimal tables
   where one exists. */
#include <math.h>
#include "cms_quadrature.h"

PetscErrorCode CmsQuadGaussLegendre(PetscInt n, PetscReal x[], PetscReal w[])
{
  PetscFunctionBeginUser;
  switch (n) {
  case 1:
    x[0] = 0.0;
    w[0] = 2.0;
    break;
  case 2:
    x[0] = -1.0 / PetscSqrtReal(3.0);
    x[1] = -x[0];
    w[0] = w[1] = 1.0;
    break;
  case 3:
    x[0] = -PetscSqrtReal(0.6);
    x[1] = 0.0;
    x[2] = -x[0];
    w[0] = w[2] = 5.0 / 9.0;
    w[1]        = 8.0 / 9.0;
    break;
  case 4: {
    /* x = +-sqrt(3/7 -+ 2/7 sqrt(6/5)), w = (18 +- sqrt(30)) / 36 */
    const PetscReal xi = PetscSqrtReal(3.0 / 7.0 - 2.0 / 7.0 * PetscSqrtReal(1.2)), xo = PetscSqrtReal(3.0 / 7.0 + 2.0 / 7.0 * PetscSqrtReal(1.2));
    const PetscReal wi = (18.0 + PetscSqrtReal(30.0)) / 36.0, wo = (18.0 - PetscSqrtReal(30.0)) / 36.0;
    x[0] = -xo;
    x[1] = -xi;
    x[2] = xi;
    x[3] = xo;
    w[0] = w[3] = wo;
    w[1] = w[2] = wi;
  } break;
  default:
    SETERRQ(PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Gauss-Legendre rule with %" PetscInt_FMT " points is not tabulated (1..4)", n);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode CmsQuadTriangle(PetscInt degree, CmsQuadRule *rule)
{
  PetscFunctionBeginUser;
  PetscCheck(degree >= 0 && degree <= 2, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "no triangle rule of degree %" PetscInt_FMT " is tabulated (0..2)", degree);
  PetscCall(PetscMemzero(rule, sizeof(*rule)));
  if (degree <= 1) {
    rule->n        = 1;
    rule->degree   = 1;
    rule->xi[0][0] = rule->xi[0][1] = 1.0 / 3.0;
    rule->w[0]                      = 0.5;
  } else {
    /* Strang-Fix 3-point rule, interior points (2/3, 1/6, 1/6) in barycentric coordinates */
    static const PetscReal p[3][2] = {
      {1.0 / 6.0, 1.0 / 6.0},
      {2.0 / 3.0, 1.0 / 6.0},
      {1.0 / 6.0, 2.0 / 3.0}
    };
    rule->n      = 3;
    rule->degree = 2;
    for (PetscInt q = 0; q < 3; q++) {
      rule->xi[q][0] = p[q][0];
      rule->xi[q][1] = p[q][1];
      rule->w[q]     = 1.0 / 6.0;
    }
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Append the points of one symmetry orbit of the tetrahedron, given by the barycentric
   coordinates of its first point, with weight w each. */
static void TetOrbit(CmsQuadRule *rule, PetscInt norbit, const PetscReal (*bary)[4], PetscReal w)
{
  for (PetscInt k = 0; k < norbit; k++) {
    /* reference coordinates are the barycentric coordinates of vertices 1, 2, 3 */
    rule->xi[rule->n][0] = bary[k][1];
    rule->xi[rule->n][1] = bary[k][2];
    rule->xi[rule->n][2] = bary[k][3];
    rule->w[rule->n]     = w;
    rule->n++;
  }
}

PetscErrorCode CmsQuadTet(PetscInt degree, CmsQuadRule *rule)
{
  PetscFunctionBeginUser;
  PetscCheck(degree >= 0 && degree <= 5, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "no tetrahedron rule of degree %" PetscInt_FMT " is tabulated (0..5)", degree);
  PetscCall(PetscMemzero(rule, sizeof(*rule)));
  if (degree <= 1) {
    const PetscReal c[1][4] = {
      {0.25, 0.25, 0.25, 0.25}
    };
    TetOrbit(rule, 1, c, 1.0 / 6.0);
    rule->degree = 1;
  } else if (degree == 2) {
    /* 4 points (a, b, b, b), a = (5 + 3 sqrt5)/20, b = (5 - sqrt5)/20, weights 1/24 */
    const PetscReal a = (5.0 + 3.0 * PetscSqrtReal(5.0)) / 20.0, b = (5.0 - PetscSqrtReal(5.0)) / 20.0;
    const PetscReal c[4][4] = {
      {a, b, b, b},
      {b, a, b, b},
      {b, b, a, b},
      {b, b, b, a}
    };
    TetOrbit(rule, 4, c, 1.0 / 24.0);
    rule->degree = 2;
  } else {
    /* 14 points, degree 5, positive weights, all points interior (the symmetric 14-point rule,
       e.g. Walkington 2000): the 6 permutations of (a, a, 1/2-a, 1/2-a) and two orbits of
       4 points (b, b, b, 1-3b). Weights for the reference volume 1/6; the 16 digits given
       reproduce all monomials of degree <= 5 to ~1e-15 (checked in tests/test_elements.c). */
    const PetscReal a6 = 0.0455037041256496, w6 = 0.007091003462846911;
    const PetscReal b1 = 0.0927352503108912, w1 = 0.01224884051939366;
    const PetscReal b2 = 0.3108859192633006, w2 = 0.01878132095300264;
    const PetscReal e  = 0.5 - a6;
    const PetscReal c6[6][4] = {
      {a6, a6, e,  e },
      {a6, e,  a6, e },
      {a6, e,  e,  a6},
      {e,  a6, a6, e },
      {e,  a6, e,  a6},
      {e,  e,  a6, a6}
    };
    const PetscReal c1[4][4] = {
      {1.0 - 3.0 * b1, b1,             b1,             b1            },
      {b1,             1.0 - 3.0 * b1, b1,             b1            },
      {b1,             b1,             1.0 - 3.0 * b1, b1            },
      {b1,             b1,             b1,             1.0 - 3.0 * b1}
    };
    const PetscReal c2[4][4] = {
      {1.0 - 3.0 * b2, b2,             b2,             b2            },
      {b2,             1.0 - 3.0 * b2, b2,             b2            },
      {b2,             b2,             1.0 - 3.0 * b2, b2            },
      {b2,             b2,             b2,             1.0 - 3.0 * b2}
    };
    TetOrbit(rule, 6, c6, w6);
    TetOrbit(rule, 4, c1, w1);
    TetOrbit(rule, 4, c2, w2);
    rule->degree = 5;
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode CmsQuadHex(PetscInt n, CmsQuadRule *rule)
{
  PetscReal x[4], w[4];

  PetscFunctionBeginUser;
  PetscCheck(n >= 1 && n * n * n <= CMS_QUAD_MAX_POINTS, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "hexahedron rule with %" PetscInt_FMT "^3 points is not supported (1..3)", n);
  PetscCall(CmsQuadGaussLegendre(n, x, w));
  PetscCall(PetscMemzero(rule, sizeof(*rule)));
  for (PetscInt k = 0; k < n; k++)
    for (PetscInt j = 0; j < n; j++)
      for (PetscInt i = 0; i < n; i++) {
        rule->xi[rule->n][0] = x[i];
        rule->xi[rule->n][1] = x[j];
        rule->xi[rule->n][2] = x[k];
        rule->w[rule->n]     = w[i] * w[j] * w[k];
        rule->n++;
      }
  rule->degree = 2 * n - 1;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode CmsQuadWedge(PetscInt tri_degree, PetscInt n, CmsQuadRule *rule)
{
  CmsQuadRule tri;
  PetscReal   x[4], w[4];

  PetscFunctionBeginUser;
  PetscCall(CmsQuadTriangle(tri_degree, &tri));
  PetscCall(CmsQuadGaussLegendre(n, x, w));
  PetscCheck(tri.n * n <= CMS_QUAD_MAX_POINTS, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "wedge rule with %" PetscInt_FMT " x %" PetscInt_FMT " points is too large", tri.n, n);
  PetscCall(PetscMemzero(rule, sizeof(*rule)));
  for (PetscInt k = 0; k < n; k++)
    for (PetscInt q = 0; q < tri.n; q++) {
      rule->xi[rule->n][0] = tri.xi[q][0];
      rule->xi[rule->n][1] = tri.xi[q][1];
      rule->xi[rule->n][2] = x[k];
      rule->w[rule->n]     = tri.w[q] * w[k];
      rule->n++;
    }
  rule->degree = PetscMin(tri.degree, 2 * n - 1);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Flat 3- and 4-node shell elements with 6 DOF per node (ux uy uz rx ry rz), see docs/theory/shells.md.
     Membrane: the ANDES optimal membrane triangle OPT with corner drilling rotations (Felippa
       2003); the quad is the mean of its two triangulations (four OPT triangles, weight 1/2).
     Bending: discrete Kirchhoff, the rotations beta of the normal quadratic (DKT, Batoz, Bathe &
       Ho 1980) or serendipity (DKQ, Batoz & Tahar 1982) with the mid-edge values eliminated by
       the Kirchhoff constraints along each edge.
     Mass: linear/bilinear interpolation of every nodal dof, rho t on the translations, rho t^3/12
       on the rotations; or its row sums (lumped).
   Everything is built in the element's mean plane (local axes, origin at the centroid) and moved
   to global axes, with rigid links from the nodes of a warped quad to the mean plane. */
#include <math.h>
#include "cms_element.h"
#include "cms_quadrature.h"

#define MAXN 4
#define MAXD (6 * MAXN)

/* A corner of the element (twice the area of the triangle it makes with its two neighbours, in
   the mean plane) of at most shape_rtol times the square of the longest edge is degenerate */
static const PetscReal shape_rtol = 1e-10;
/* A quad whose two triangles (either diagonal) make this angle (degrees) or more is folded */
static const PetscReal fold_angle = 90.0;

typedef struct {
  PetscInt  nen;
  PetscReal R[3][3];  /* rows: the local axes e1, e2, e3 = n in global components */
  PetscReal X[MAXN];  /* node coordinates in the mean plane (local axes, origin at the centroid) */
  PetscReal Y[MAXN];
  PetscReal h[MAXN];  /* heights of the nodes above the mean plane (warped quads) */
  PetscReal len[MAXN], sx[MAXN], sy[MAXN]; /* edge k = (k, k+1): length and unit tangent */
  PetscReal area, warp;
} ShellGeom;

/* Shape functions at one point, physical derivatives in the local axes */
typedef struct {
  PetscReal N[MAXN], Nx[MAXN], Ny[MAXN]; /* linear / bilinear node functions */
  PetscReal Q[MAXN], Qx[MAXN], Qy[MAXN]; /* edge functions: 4 L_i L_j (tri), serendipity mid-edge (quad) */
  PetscReal detJ;
} ShellPoint;

static void Cross(const PetscReal a[3], const PetscReal b[3], PetscReal c[3])
{
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}
static PetscReal Dot(const PetscReal a[3], const PetscReal b[3])
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
static PetscReal Norm(const PetscReal a[3])
{
  return PetscSqrtReal(Dot(a, a));
}

static PetscErrorCode CheckInput(CmsElemType type, const CmsMaterial *mat, const CmsShellSection *sec)
{
  PetscFunctionBeginUser;
  PetscCheck(type == CMS_ELEM_TRI3 || type == CMS_ELEM_QUAD4, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "element type %d is not a shell (tri3 or quad4)", (int)type);
  PetscCheck(mat->E > 0.0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "shell: Young's modulus E = %g must be positive", (double)mat->E);
  PetscCheck(mat->nu > -1.0 && mat->nu < 0.5, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "shell: Poisson ratio nu = %g must lie in (-1, 0.5)", (double)mat->nu);
  PetscCheck(mat->rho >= 0.0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "shell: density rho = %g must be non-negative", (double)mat->rho);
  PetscCheck(sec->t > 0.0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "shell section: thickness t = %g must be positive", (double)sec->t);
  PetscCheck(sec->bend_ratio > 0.0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "shell section: bending stiffness ratio 12I/t^3 = %g must be positive", (double)sec->bend_ratio);
  PetscCheck(sec->shear_ratio >= 0.0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "shell section: transverse shear thickness ratio TS/t = %g must be non-negative", (double)sec->shear_ratio);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Angle (degrees) between the normals of the triangles (a, b, c) and (a, c, d) */
static PetscReal FoldAngle(const PetscReal x[], PetscInt a, PetscInt b, PetscInt c, PetscInt d)
{
  PetscReal ab[3], ac[3], ad[3], n1[3], n2[3], cs;

  for (PetscInt i = 0; i < 3; i++) {
    ab[i] = x[3 * b + i] - x[3 * a + i];
    ac[i] = x[3 * c + i] - x[3 * a + i];
    ad[i] = x[3 * d + i] - x[3 * a + i];
  }
  Cross(ab, ac, n1);
  Cross(ac, ad, n2);
  cs = Dot(n1, n2) / (Norm(n1) * Norm(n2));
  return acos(PetscMax(-1.0, PetscMin(1.0, cs))) * 180.0 / PETSC_PI;
}

/* Local frame, mean-plane coordinates and shape checks.
   Normal: n = (x1 - x0) x (x2 - x0) (tri) or the cross product of the diagonals
   (x2 - x0) x (x3 - x1) (quad), whose plane through the centroid is the mean plane: the nodes of
   a quad lie at heights +h, -h, +h, -h above it. e1 along x1 - x0 (tri) or the diagonal x2 - x0
   (quad), both normal to n; e2 = n x e1. */
static PetscErrorCode ShellGeometry(CmsElemType type, const PetscReal x[], ShellGeom *g)
{
  const char     *name = CmsElemTypeNames[type];
  const PetscInt  nen  = type == CMS_ELEM_TRI3 ? 3 : 4;
  PetscReal       c[3] = {0, 0, 0}, d1[3], d2[3], n[3], nn, lmax2 = 0, e1n;

  PetscFunctionBeginUser;
  g->nen = nen;
  for (PetscInt a = 0; a < nen; a++)
    for (PetscInt i = 0; i < 3; i++) c[i] += x[3 * a + i] / nen;
  for (PetscInt a = 0; a < nen; a++)
    for (PetscInt b = a + 1; b < nen; b++) {
      PetscReal d[3];
      for (PetscInt i = 0; i < 3; i++) d[i] = x[3 * b + i] - x[3 * a + i];
      lmax2 = PetscMax(lmax2, Dot(d, d));
    }
  for (PetscInt i = 0; i < 3; i++) {
    d1[i] = (nen == 3 ? x[3 + i] : x[6 + i]) - x[i];
    d2[i] = nen == 3 ? x[6 + i] - x[i] : x[9 + i] - x[3 + i];
  }
  Cross(d1, d2, n);
  nn = Norm(n);
  PetscCheck(lmax2 > 0.0 && nn > shape_rtol * lmax2, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "degenerate %s shell element: zero area (coincident or collinear nodes; |n| = %g, longest node distance %g)", name, (double)nn, (double)PetscSqrtReal(lmax2));
  e1n = Norm(d1);
  for (PetscInt i = 0; i < 3; i++) {
    g->R[2][i] = n[i] / nn;
    g->R[0][i] = d1[i] / e1n;
  }
  Cross(g->R[2], g->R[0], g->R[1]);
  g->area = 0.5 * nn;
  for (PetscInt a = 0; a < nen; a++) {
    PetscReal r[3];
    for (PetscInt i = 0; i < 3; i++) r[i] = x[3 * a + i] - c[i];
    g->X[a] = Dot(g->R[0], r);
    g->Y[a] = Dot(g->R[1], r);
    g->h[a] = nen == 3 ? 0.0 : Dot(g->R[2], r);
  }
  /* corners of the mean-plane polygon: positive for a convex polygon ordered about n */
  for (PetscInt a = 0; a < nen; a++) {
    const PetscInt  b = (a + 1) % nen, p = (a + nen - 1) % nen;
    const PetscReal J = (g->X[b] - g->X[a]) * (g->Y[p] - g->Y[a]) - (g->Y[b] - g->Y[a]) * (g->X[p] - g->X[a]);

    PetscCheck(J > -shape_rtol * lmax2, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "%s shell element has a re-entrant or inverted corner at local node %" PetscInt_FMT " (concave, bow-tie or mis-ordered nodes: corner Jacobian %g < 0)", name, a, (double)J);
    PetscCheck(J > shape_rtol * lmax2, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "degenerate %s shell element: zero corner at local node %" PetscInt_FMT " (coincident or collinear nodes; corner Jacobian %g)", name, a, (double)J);
  }
  g->warp = 0.0;
  if (nen == 4) {
    const PetscReal w02 = FoldAngle(x, 0, 1, 2, 3), w13 = FoldAngle(x, 1, 2, 3, 0);
    g->warp = PetscMax(w02, w13);
    PetscCheck(g->warp < fold_angle, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "folded quad4 shell element: its triangles make an angle of %g degrees across diagonal 0-2 and %g across 1-3 (limit %g)", (double)w02, (double)w13, (double)fold_angle);
  }
  for (PetscInt k = 0; k < nen; k++) {
    const PetscInt  j  = (k + 1) % nen;
    const PetscReal dx = g->X[j] - g->X[k], dy = g->Y[j] - g->Y[k];
    g->len[k] = PetscSqrtReal(dx * dx + dy * dy);
    g->sx[k]  = dx / g->len[k];
    g->sy[k]  = dy / g->len[k];
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Node functions N (linear triangle, bilinear quad: also the geometry) and edge functions Q
   (Q_k = 1 at the middle of edge k = (k, k+1), 0 at the nodes and on the other edges) at the
   reference point (xi, eta), with their derivatives in the local axes. Triangle: L = (1 - xi -
   eta, xi, eta), Q_k = 4 L_k L_k+1. Quad on [-1,1]^2, nodes (-1,-1) (1,-1) (1,1) (-1,1):
   Q_0 = (1 - xi^2)(1 - eta)/2, Q_1 = (1 + xi)(1 - eta^2)/2, Q_2 = (1 - xi^2)(1 + eta)/2,
   Q_3 = (1 - xi)(1 - eta^2)/2. */
static void ShellShape(const ShellGeom *g, PetscReal xi, PetscReal eta, ShellPoint *p)
{
  PetscReal dN[MAXN][2], dQ[MAXN][2], J[2][2] = {{0, 0}, {0, 0}}, inv[2][2];

  if (g->nen == 3) {
    const PetscReal L[3] = {1.0 - xi - eta, xi, eta}, dL[3][2] = {{-1, -1}, {1, 0}, {0, 1}};
    for (PetscInt a = 0; a < 3; a++) {
      const PetscInt b = (a + 1) % 3;
      p->N[a]  = L[a];
      dN[a][0] = dL[a][0];
      dN[a][1] = dL[a][1];
      p->Q[a]  = 4.0 * L[a] * L[b];
      dQ[a][0] = 4.0 * (dL[a][0] * L[b] + L[a] * dL[b][0]);
      dQ[a][1] = 4.0 * (dL[a][1] * L[b] + L[a] * dL[b][1]);
    }
  } else {
    static const PetscReal ref[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    for (PetscInt a = 0; a < 4; a++) {
      p->N[a]  = 0.25 * (1.0 + ref[a][0] * xi) * (1.0 + ref[a][1] * eta);
      dN[a][0] = 0.25 * ref[a][0] * (1.0 + ref[a][1] * eta);
      dN[a][1] = 0.25 * ref[a][1] * (1.0 + ref[a][0] * xi);
    }
    p->Q[0]  = 0.5 * (1.0 - xi * xi) * (1.0 - eta);
    dQ[0][0] = -xi * (1.0 - eta);
    dQ[0][1] = -0.5 * (1.0 - xi * xi);
    p->Q[1]  = 0.5 * (1.0 + xi) * (1.0 - eta * eta);
    dQ[1][0] = 0.5 * (1.0 - eta * eta);
    dQ[1][1] = -(1.0 + xi) * eta;
    p->Q[2]  = 0.5 * (1.0 - xi * xi) * (1.0 + eta);
    dQ[2][0] = -xi * (1.0 + eta);
    dQ[2][1] = 0.5 * (1.0 - xi * xi);
    p->Q[3]  = 0.5 * (1.0 - xi) * (1.0 - eta * eta);
    dQ[3][0] = -0.5 * (1.0 - eta * eta);
    dQ[3][1] = -(1.0 - xi) * eta;
  }
  /* J[r][c] = d(X, Y)_c / d(xi, eta)_r */
  for (PetscInt a = 0; a < g->nen; a++)
    for (PetscInt r = 0; r < 2; r++) {
      J[r][0] += dN[a][r] * g->X[a];
      J[r][1] += dN[a][r] * g->Y[a];
    }
  p->detJ   = J[0][0] * J[1][1] - J[0][1] * J[1][0];
  inv[0][0] = J[1][1] / p->detJ;
  inv[0][1] = -J[0][1] / p->detJ;
  inv[1][0] = -J[1][0] / p->detJ;
  inv[1][1] = J[0][0] / p->detJ;
  for (PetscInt a = 0; a < g->nen; a++) {
    p->Nx[a] = inv[0][0] * dN[a][0] + inv[0][1] * dN[a][1];
    p->Ny[a] = inv[1][0] * dN[a][0] + inv[1][1] * dN[a][1];
    p->Qx[a] = inv[0][0] * dQ[a][0] + inv[0][1] * dQ[a][1];
    p->Qy[a] = inv[1][0] * dQ[a][0] + inv[1][1] * dQ[a][1];
  }
}

/* Curvature rows Bb[3][6 nen] (kappa_xx, kappa_yy, kappa_xy) = (bx,x, by,y, bx,y + by,x) of the
   discrete Kirchhoff rotations beta (u = z beta through the thickness, beta = -grad w where
   Kirchhoff holds). Nodal beta_a = (ry_a, -rx_a). beta = sum_a N_a beta_a + sum_k Q_k db_k with,
   on edge k = (i, j) of length l and tangent s, the mid-edge correction
     db_k = -(3/2) s [ (w_j - w_i)/l + s.(beta_i + beta_j)/2 ]
   which makes the tangential rotation at mid-edge that of the cubic w along the edge and the
   normal rotation linear (the DKT/DKQ constraints). */
static void BendingB(const ShellGeom *g, const ShellPoint *p, PetscReal Bb[3][MAXD])
{
  const PetscInt nen = g->nen, nd = 6 * nen;
  PetscReal      bxx[MAXD] = {0}, bxy[MAXD] = {0}, byx[MAXD] = {0}, byy[MAXD] = {0}; /* d beta_x/dx, d beta_x/dy, ... */

  for (PetscInt a = 0; a < nen; a++) {
    const PetscInt rx = 6 * a + 3, ry = 6 * a + 4;
    bxx[ry] += p->Nx[a];
    bxy[ry] += p->Ny[a];
    byx[rx] -= p->Nx[a];
    byy[rx] -= p->Ny[a];
  }
  for (PetscInt k = 0; k < nen; k++) {
    const PetscInt  ends[2] = {k, (k + 1) % nen};
    const PetscReal sx = g->sx[k], sy = g->sy[k], cw = 1.5 / g->len[k];

    for (PetscInt e = 0; e < 2; e++) {
      const PetscInt  a = ends[e], w = 6 * a + 2, rx = 6 * a + 3, ry = 6 * a + 4;
      /* coefficients of s in db_k per unit w_a, ry_a, rx_a: -(3/2)(w_j - w_i)/l and
         -(3/4) s.beta_a with s.beta_a = sx ry_a - sy rx_a */
      const PetscReal cw_a = e == 0 ? cw : -cw, cry = -0.75 * sx, crx = 0.75 * sy;

      bxx[w] += cw_a * sx * p->Qx[k], bxy[w] += cw_a * sx * p->Qy[k];
      byx[w] += cw_a * sy * p->Qx[k], byy[w] += cw_a * sy * p->Qy[k];
      bxx[ry] += cry * sx * p->Qx[k], bxy[ry] += cry * sx * p->Qy[k];
      byx[ry] += cry * sy * p->Qx[k], byy[ry] += cry * sy * p->Qy[k];
      bxx[rx] += crx * sx * p->Qx[k], bxy[rx] += crx * sx * p->Qy[k];
      byx[rx] += crx * sy * p->Qx[k], byy[rx] += crx * sy * p->Qy[k];
    }
  }
  for (PetscInt c = 0; c < nd; c++) {
    Bb[0][c] = bxx[c];
    Bb[1][c] = byy[c];
    Bb[2][c] = bxy[c] + byx[c];
  }
}

/* Plane-stress elasticity C (3x3, engineering shear) times the factor f */
static void PlaneStress(const CmsMaterial *mat, PetscReal f, PetscReal C[3][3])
{
  const PetscReal c = f * mat->E / (1.0 - mat->nu * mat->nu);
  C[0][0] = C[1][1] = c;
  C[0][1] = C[1][0] = c * mat->nu;
  C[2][2]           = c * 0.5 * (1.0 - mat->nu);
  C[0][2] = C[2][0] = C[1][2] = C[2][1] = 0.0;
}

/* ANDES optimal membrane triangle OPT (Felippa 2003, "A study of optimal membrane triangles with
   drilling freedoms", CMAME 192, 2125-2168) on the triangle (1, 2, 3) of an element, dofs
   (u, v, thz) per corner, x_ij = x_i - x_j, A its area:
     K = K_b + K_h
     K_b = Lb (tC) Lb^T / (4A)   basic stiffness: constant strain with Allman-type boundary
       displacements (mid-edge normal displacement alpha_b (l/8)(thz_j - thz_i)), alpha_b = 3/2,
       lumped by Lb (9 x 3), for corner i of the cycle (i, j, k):
         [y_jk, 0, x_kj], [0, x_kj, y_jk],
         alpha_b [y_jk (y_ik - y_ji)/6, x_kj (x_ki - x_ij)/6, (x_ki y_ik - x_ij y_ji)/3]
     K_h = T^T [(3/4) beta0 A sum_m Q_m^T Te^T (tC) Te Q_m] T   higher-order stiffness: the
       deviatoric corner rotations T q = thz_i - omega_0 (omega_0 the rotation of the constant-
       strain field) give natural (side) strains Q_i T q at corner i, linear between corners,
       Q_m their mid-edge values; Te turns side strains into Cartesian ones;
       beta0 = max((1 - 4 nu^2)/2, 1/100), beta_1..9 = 1 2 1 0 1 -1 -1 -1 -2.
   K_h vanishes on every linear displacement field (rigid motions included, with thz the
   rotation of the field: the deviatoric rotations are zero), so the membrane patch test is
   passed by K_b alone; K_b is exact for constant strain (Felippa's consistency). */
static const PetscReal opt_alpha_b = 1.5;

typedef struct {
  PetscReal Lb[9][3];
  PetscReal T[3][9];
  PetscReal Te[3][3];
  PetscReal Q[3][3][3]; /* Q_1, Q_2, Q_3 */
  PetscReal A, beta0;
} OptData;

static void OptSetUp(const PetscReal X[3], const PetscReal Y[3], const CmsMaterial *mat, OptData *o)
{
  static const PetscReal beta[10] = {0, 1, 2, 1, 0, 1, -1, -1, -1, -2};
  /* Q_1 has beta 1..9 row-wise, Q_2 and Q_3 the permutations (9 7 8; 3 1 2; 6 4 5), (5 6 4; 8 9 7; 2 3 1) */
  static const PetscInt  perm[3][3][3] = {
    {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}},
    {{9, 7, 8}, {3, 1, 2}, {6, 4, 5}},
    {{5, 6, 4}, {8, 9, 7}, {2, 3, 1}}
  };
  const PetscReal ab  = opt_alpha_b;
  const PetscReal x12 = X[0] - X[1], x21 = -x12, x13 = X[0] - X[2], x31 = -x13, x23 = X[1] - X[2], x32 = -x23;
  const PetscReal y12 = Y[0] - Y[1], y21 = -y12, y13 = Y[0] - Y[2], y31 = -y13, y23 = Y[1] - Y[2], y32 = -y23;
  const PetscReal l21 = x21 * x21 + y21 * y21, l32 = x32 * x32 + y32 * y32, l13 = x13 * x13 + y13 * y13;
  const PetscReal A = 0.5 * (y21 * x13 - x21 * y13), ll[3] = {l21, l32, l13};
  const PetscReal Lb[9][3] = {
    {y23,                        0,                          x32                            },
    {0,                          x32,                        y23                            },
    {ab * y23 * (y13 - y21) / 6, ab * x32 * (x31 - x12) / 6, ab * (x31 * y13 - x12 * y21) / 3},
    {y31,                        0,                          x13                            },
    {0,                          x13,                        y31                            },
    {ab * y31 * (y21 - y32) / 6, ab * x13 * (x12 - x23) / 6, ab * (x12 * y21 - x23 * y32) / 3},
    {y12,                        0,                          x21                            },
    {0,                          x21,                        y12                            },
    {ab * y12 * (y32 - y13) / 6, ab * x21 * (x23 - x31) / 6, ab * (x23 * y32 - x31 * y13) / 3}
  };
  /* Cartesian strains from the extensional strains along the sides 21, 32, 13 */
  const PetscReal Te[3][3] = {
    {y23 * y13 * l21,                 y31 * y21 * l32,                 y12 * y32 * l13                },
    {x23 * x13 * l21,                 x31 * x21 * l32,                 x12 * x32 * l13                },
    {(y23 * x31 + x32 * y13) * l21, (y31 * x12 + x13 * y21) * l32, (y12 * x23 + x21 * y32) * l13}
  };
  /* omega_0 = -(x32 u1 + y32 v1 + x13 u2 + y13 v2 + x21 u3 + y21 v3) / (4A) */
  const PetscReal w[6] = {x32, y32, x13, y13, x21, y21};

  o->A     = A;
  o->beta0 = PetscMax(0.5 * (1.0 - 4.0 * mat->nu * mat->nu), 0.01);
  for (PetscInt i = 0; i < 9; i++)
    for (PetscInt j = 0; j < 3; j++) o->Lb[i][j] = Lb[i][j];
  for (PetscInt i = 0; i < 3; i++)
    for (PetscInt j = 0; j < 3; j++) o->Te[i][j] = Te[i][j] / (4.0 * A * A);
  for (PetscInt i = 0; i < 3; i++)
    for (PetscInt a = 0; a < 3; a++) {
      o->T[i][3 * a]     = w[2 * a] / (4.0 * A);
      o->T[i][3 * a + 1] = w[2 * a + 1] / (4.0 * A);
      o->T[i][3 * a + 2] = i == a ? 1.0 : 0.0;
    }
  for (PetscInt c = 0; c < 3; c++)
    for (PetscInt r = 0; r < 3; r++)
      for (PetscInt k = 0; k < 3; k++) o->Q[c][r][k] = 2.0 * A / 3.0 * beta[perm[c][r][k]] / ll[r];
}

/* The OPT triangles of an element: the element itself, or both triangulations of the quad,
   weight 1/2 each */
static const PetscInt opt_tri[4][3] = {
  {0, 1, 2},
  {0, 2, 3},
  {1, 2, 3},
  {3, 0, 1}
};

/* Local dof of membrane dof i (corner i/3 of triangle tri, component u, v, thz) */
static PetscInt OptDof(const PetscInt tri[3], PetscInt i)
{
  return 6 * tri[i / 3] + (i % 3 == 2 ? 5 : i % 3);
}

/* Adds weight times the OPT stiffness of the element's triangle tri to the upper triangle of Kl */
static void OptStiffness(const ShellGeom *g, const PetscInt tri[3], PetscReal weight, const CmsMaterial *mat, const CmsShellSection *sec, PetscReal Kl[])
{
  const PetscInt  nd = 6 * g->nen;
  const PetscReal X[3] = {g->X[tri[0]], g->X[tri[1]], g->X[tri[2]]}, Y[3] = {g->Y[tri[0]], g->Y[tri[1]], g->Y[tri[2]]};
  OptData         o;
  PetscReal       C[3][3], Cn[3][3], LC[9][3], Kt[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};

  OptSetUp(X, Y, mat, &o);
  PlaneStress(mat, sec->t, C);
  for (PetscInt i = 0; i < 9; i++)
    for (PetscInt j = 0; j < 3; j++) LC[i][j] = o.Lb[i][0] * C[0][j] + o.Lb[i][1] * C[1][j] + o.Lb[i][2] * C[2][j];
  /* Cn = Te^T tC Te */
  for (PetscInt i = 0; i < 3; i++)
    for (PetscInt j = 0; j < 3; j++) {
      Cn[i][j] = 0;
      for (PetscInt k = 0; k < 3; k++)
        for (PetscInt l = 0; l < 3; l++) Cn[i][j] += o.Te[k][i] * C[k][l] * o.Te[l][j];
    }
  /* (3/4) beta0 A sum over the mid-edge values (Q_1+Q_2)/2, (Q_2+Q_3)/2, (Q_3+Q_1)/2 */
  for (PetscInt m = 0; m < 3; m++) {
    PetscReal Qm[3][3], CQ[3][3];
    for (PetscInt r = 0; r < 3; r++)
      for (PetscInt k = 0; k < 3; k++) Qm[r][k] = 0.5 * (o.Q[m][r][k] + o.Q[(m + 1) % 3][r][k]);
    for (PetscInt r = 0; r < 3; r++)
      for (PetscInt k = 0; k < 3; k++) CQ[r][k] = Cn[r][0] * Qm[0][k] + Cn[r][1] * Qm[1][k] + Cn[r][2] * Qm[2][k];
    for (PetscInt i = 0; i < 3; i++)
      for (PetscInt j = 0; j < 3; j++) Kt[i][j] += 0.75 * o.beta0 * o.A * (Qm[0][i] * CQ[0][j] + Qm[1][i] * CQ[1][j] + Qm[2][i] * CQ[2][j]);
  }
  for (PetscInt i = 0; i < 9; i++)
    for (PetscInt j = 0; j < 9; j++) {
      const PetscInt r = OptDof(tri, i), c = OptDof(tri, j);
      PetscReal      v = 0.25 / o.A * (LC[i][0] * o.Lb[j][0] + LC[i][1] * o.Lb[j][1] + LC[i][2] * o.Lb[j][2]);
      if (r > c) continue;
      for (PetscInt k = 0; k < 3; k++)
        for (PetscInt l = 0; l < 3; l++) v += o.T[k][i] * Kt[k][l] * o.T[l][j];
      Kl[r * nd + c] += weight * v;
    }
}

/* Quadrature of the bending stiffness and the mass: 3-point (degree 2) triangle, 2 x 2 Gauss quad */
static PetscErrorCode ShellRule(PetscInt nen, CmsQuadRule *rule)
{
  PetscFunctionBeginUser;
  if (nen == 3) PetscCall(CmsQuadTriangle(2, rule));
  else {
    PetscReal gx[2], gw[2];
    PetscCall(CmsQuadGaussLegendre(2, gx, gw));
    PetscCall(PetscMemzero(rule, sizeof(*rule)));
    rule->n      = 4;
    rule->degree = 3;
    for (PetscInt i = 0; i < 2; i++)
      for (PetscInt j = 0; j < 2; j++) {
        rule->xi[2 * i + j][0] = gx[j];
        rule->xi[2 * i + j][1] = gx[i];
        rule->w[2 * i + j]     = gw[i] * gw[j];
      }
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Local stiffness (upper triangle) in the mean-plane frame: DKT/DKQ bending int Bb^T Db Bb dA
   plus the OPT membrane */
static PetscErrorCode LocalStiffness(const ShellGeom *g, const CmsMaterial *mat, const CmsShellSection *sec, PetscReal Kl[])
{
  const PetscInt  nd = 6 * g->nen, nt = g->nen == 3 ? 1 : 4;
  const PetscReal t  = sec->t;
  PetscReal       Cb[3][3], Bb[3][MAXD], CB[3][MAXD];
  CmsQuadRule     rule;
  ShellPoint      p;

  PetscFunctionBeginUser;
  PetscCall(PetscArrayzero(Kl, nd * nd));
  PlaneStress(mat, sec->bend_ratio * t * t * t / 12.0, Cb);
  PetscCall(ShellRule(g->nen, &rule));
  for (PetscInt q = 0; q < rule.n; q++) {
    const PetscReal w = rule.w[q];
    ShellShape(g, rule.xi[q][0], rule.xi[q][1], &p);
    BendingB(g, &p, Bb);
    for (PetscInt r = 0; r < 3; r++)
      for (PetscInt c = 0; c < nd; c++) CB[r][c] = w * p.detJ * (Cb[r][0] * Bb[0][c] + Cb[r][1] * Bb[1][c] + Cb[r][2] * Bb[2][c]);
    for (PetscInt i = 0; i < nd; i++)
      for (PetscInt j = i; j < nd; j++) Kl[i * nd + j] += Bb[0][i] * CB[0][j] + Bb[1][i] * CB[1][j] + Bb[2][i] * CB[2][j];
  }
  for (PetscInt k = 0; k < nt; k++) OptStiffness(g, opt_tri[k], nt == 1 ? 1.0 : 0.5, mat, sec, Kl);
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Integrals m_ab = int N_a N_b dA (nen x nen) */
static PetscErrorCode ScalarMass(const ShellGeom *g, PetscReal m[MAXN][MAXN])
{
  CmsQuadRule rule;
  ShellPoint  p;

  PetscFunctionBeginUser;
  PetscCall(ShellRule(g->nen, &rule));
  for (PetscInt a = 0; a < g->nen; a++)
    for (PetscInt b = 0; b < g->nen; b++) m[a][b] = 0.0;
  for (PetscInt q = 0; q < rule.n; q++) {
    ShellShape(g, rule.xi[q][0], rule.xi[q][1], &p);
    for (PetscInt a = 0; a < g->nen; a++)
      for (PetscInt b = a; b < g->nen; b++) m[a][b] += rule.w[q] * p.detJ * p.N[a] * p.N[b];
  }
  for (PetscInt a = 0; a < g->nen; a++)
    for (PetscInt b = 0; b < a; b++) m[a][b] = m[b][a];
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Node a's transformation q_local = T_a q_global (6x6): u_l = R u + h_a S R theta, th_l = R theta,
   where the rigid link from the node to its projection x - h_a n adds -h_a theta x n, i.e.
   (-h_a th_ly, +h_a th_lx, 0) in local axes: S R = [-e2; e1; 0]. */
static void NodeTransform(const ShellGeom *g, PetscInt a, PetscReal T[6][6])
{
  for (PetscInt i = 0; i < 6; i++)
    for (PetscInt j = 0; j < 6; j++) T[i][j] = 0.0;
  for (PetscInt i = 0; i < 3; i++)
    for (PetscInt j = 0; j < 3; j++) T[i][j] = T[3 + i][3 + j] = g->R[i][j];
  for (PetscInt j = 0; j < 3; j++) {
    T[0][3 + j] = -g->h[a] * g->R[1][j];
    T[1][3 + j] = g->h[a] * g->R[0][j];
  }
}

/* A_global = T^T A_local T from the upper triangle of A_local; writes every entry of Ag and
   mirrors its upper triangle, so Ag is exactly symmetric */
static void ToGlobal(const ShellGeom *g, const PetscReal Al[], PetscReal Ag[])
{
  const PetscInt nen = g->nen, nd = 6 * nen;
  PetscReal      T[MAXN][6][6];

  for (PetscInt a = 0; a < nen; a++) NodeTransform(g, a, T[a]);
  for (PetscInt a = 0; a < nen; a++)
    for (PetscInt b = a; b < nen; b++) {
      PetscReal A[6][6], AT[6][6];
      /* the local block (a, b) from the stored upper triangle */
      for (PetscInt i = 0; i < 6; i++)
        for (PetscInt j = 0; j < 6; j++) {
          const PetscInt r = 6 * a + i, c = 6 * b + j;
          A[i][j] = r <= c ? Al[r * nd + c] : Al[c * nd + r];
        }
      for (PetscInt i = 0; i < 6; i++)
        for (PetscInt j = 0; j < 6; j++) {
          PetscReal s = 0.0;
          for (PetscInt k = 0; k < 6; k++) s += A[i][k] * T[b][k][j];
          AT[i][j] = s;
        }
      for (PetscInt i = 0; i < 6; i++)
        for (PetscInt j = (a == b ? i : 0); j < 6; j++) {
          PetscReal s = 0.0;
          for (PetscInt k = 0; k < 6; k++) s += T[a][k][i] * AT[k][j];
          Ag[(6 * a + i) * nd + 6 * b + j] = s;
          Ag[(6 * b + j) * nd + 6 * a + i] = s;
        }
    }
}

void CmsShellSectionDefault(PetscReal t, CmsShellSection *sec)
{
  sec->t           = t;
  sec->bend_ratio  = 1.0;
  sec->shear_ratio = 5.0 / 6.0;
  sec->lumped      = PETSC_FALSE;
}

PetscErrorCode CmsElemShellMatrices(CmsElemType type, const PetscReal x[], const CmsMaterial *mat, const CmsShellSection *sec, PetscReal Ke[], PetscReal Me[], PetscReal *area, PetscReal *warp)
{
  ShellGeom g;
  PetscReal Al[MAXD * MAXD];
  PetscInt  nd;

  PetscFunctionBeginUser;
  PetscCall(CheckInput(type, mat, sec));
  PetscCall(ShellGeometry(type, x, &g));
  nd = 6 * g.nen;
  if (area) *area = g.area;
  if (warp) *warp = g.warp;
  if (Ke) {
    PetscCall(LocalStiffness(&g, mat, sec, Al));
    ToGlobal(&g, Al, Ke);
  }
  if (Me) {
    const PetscReal rt = mat->rho * sec->t, rr = mat->rho * sec->t * sec->t * sec->t / 12.0;
    PetscReal       m[MAXN][MAXN];

    PetscCall(ScalarMass(&g, m));
    if (sec->lumped) {
      /* row sums, the same in every axis system: no transformation */
      PetscCall(PetscArrayzero(Me, nd * nd));
      for (PetscInt a = 0; a < g.nen; a++) {
        PetscReal ma = 0.0;
        for (PetscInt b = 0; b < g.nen; b++) ma += m[a][b];
        for (PetscInt i = 0; i < 6; i++) Me[(6 * a + i) * nd + 6 * a + i] = (i < 3 ? rt : rr) * ma;
      }
    } else {
      PetscCall(PetscArrayzero(Al, nd * nd));
      for (PetscInt a = 0; a < g.nen; a++)
        for (PetscInt b = a; b < g.nen; b++)
          for (PetscInt i = 0; i < 6; i++) Al[(6 * a + i) * nd + 6 * b + i] = (i < 3 ? rt : rr) * m[a][b];
      ToGlobal(&g, Al, Me);
    }
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}


PetscErrorCode CmsElemShellFrame(CmsElemType type, const PetscReal x[], PetscReal R[9], PetscReal centroid[3], PetscReal *area, PetscReal *warp)
{
  ShellGeom g;

  PetscFunctionBeginUser;
  PetscCheck(type == CMS_ELEM_TRI3 || type == CMS_ELEM_QUAD4, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "element type %d is not a shell (tri3 or quad4)", (int)type);
  PetscCall(ShellGeometry(type, x, &g));
  if (R)
    for (PetscInt i = 0; i < 3; i++)
      for (PetscInt j = 0; j < 3; j++) R[3 * i + j] = g.R[i][j];
  if (centroid) {
    for (PetscInt i = 0; i < 3; i++) centroid[i] = 0.0;
    for (PetscInt a = 0; a < g.nen; a++)
      for (PetscInt i = 0; i < 3; i++) centroid[i] += x[3 * a + i] / g.nen;
  }
  if (area) *area = g.area;
  if (warp) *warp = g.warp;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode CmsElemShellNodalStress(CmsElemType type, const PetscReal x[], const CmsMaterial *mat, const CmsShellSection *sec, const PetscReal u[], PetscReal S[])
{
  static const PetscReal ref_tri[3][2] = {{0, 0}, {1, 0}, {0, 1}}, ref_quad[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  ShellGeom              g;
  PetscReal              ql[MAXD], C[3][3], Bb[3][MAXD];
  ShellPoint             p;

  PetscFunctionBeginUser;
  PetscCall(CheckInput(type, mat, sec));
  PetscCall(ShellGeometry(type, x, &g));
  /* local DOFs of every node (rigid links of a warped quad included) */
  for (PetscInt a = 0; a < g.nen; a++) {
    PetscReal T[6][6];
    NodeTransform(&g, a, T);
    for (PetscInt i = 0; i < 6; i++) {
      ql[6 * a + i] = 0.0;
      for (PetscInt j = 0; j < 6; j++) ql[6 * a + i] += T[i][j] * u[6 * a + j];
    }
  }
  PlaneStress(mat, 1.0, C);
  for (PetscInt a = 0; a < g.nen; a++) {
    const PetscReal *xi = g.nen == 3 ? ref_tri[a] : ref_quad[a];
    PetscReal        e[3] = {0, 0, 0}, k[3] = {0, 0, 0};

    ShellShape(&g, xi[0], xi[1], &p);
    /* membrane strain of the (bi)linear interpolation of the in-plane translations */
    for (PetscInt b = 0; b < g.nen; b++) {
      e[0] += p.Nx[b] * ql[6 * b];
      e[1] += p.Ny[b] * ql[6 * b + 1];
      e[2] += p.Ny[b] * ql[6 * b] + p.Nx[b] * ql[6 * b + 1];
    }
    /* curvature of the discrete Kirchhoff rotations (u = z beta through the thickness) */
    BendingB(&g, &p, Bb);
    for (PetscInt r = 0; r < 3; r++)
      for (PetscInt c = 0; c < 6 * g.nen; c++) k[r] += Bb[r][c] * ql[c];
    for (PetscInt f = 0; f < 3; f++) { /* bottom, mid, top: z = -t/2, 0, t/2 along n */
      const PetscReal z = 0.5 * (f - 1) * sec->t;
      PetscReal       s[3], Sl[3][3] = {{0}}, *Sg = &S[(a * 3 + f) * 6];

      for (PetscInt r = 0; r < 3; r++) s[r] = C[r][0] * (e[0] + z * k[0]) + C[r][1] * (e[1] + z * k[1]) + C[r][2] * (e[2] + z * k[2]);
      Sl[0][0] = s[0];
      Sl[1][1] = s[1];
      Sl[0][1] = Sl[1][0] = s[2];
      /* global tensor R^T Sl R (R: rows the local axes) */
      {
        PetscReal G[3][3];
        for (PetscInt i = 0; i < 3; i++)
          for (PetscInt j = 0; j < 3; j++) {
            G[i][j] = 0.0;
            for (PetscInt m = 0; m < 2; m++)
              for (PetscInt n = 0; n < 2; n++) G[i][j] += g.R[m][i] * Sl[m][n] * g.R[n][j];
          }
        Sg[0] = G[0][0];
        Sg[1] = G[1][1];
        Sg[2] = G[2][2];
        Sg[3] = G[0][1];
        Sg[4] = G[1][2];
        Sg[5] = G[2][0];
      }
    }
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* Two-node 3D beam (frame) element with 6 DOF per node (ux uy uz rx ry rz) and the point mass
   (Nastran CONM2-like) of a 6-DOF node.
     Stiffness: axial EA/L, torsion GJ/L, and in each local bending plane the exact two-node
     Timoshenko stiffness with the shear-flexibility parameter Phi = 12 E I / (k G A L^2)
     (Przemieniecki 1968); Phi = 0 (k = 0) is Euler-Bernoulli.
     Mass: consistent axial and torsional (linear) mass, and in each bending plane
     Przemieniecki's Phi-dependent consistent translational mass plus rotary inertia.
   Matrices are built in the local frame (x along the axis, y from the orientation vector) and
   rotated to global axes with T = blockdiag(R, R, R, R). See docs/beams.md. */
#include <math.h>
#include "cms_element.h" /* includes petscsys.h, which petscblaslapack.h needs first */
#include <petscblaslapack.h>

#define NDOF 12

/* A length below len_rtol times the largest nodal coordinate magnitude is zero */
static const PetscReal len_rtol = 1e-12;
/* The orientation vector is parallel to the axis if |e_x x v| <= par_rtol |v| (sine of the angle) */
static const PetscReal par_rtol = 1e-6;
/* Point-mass inertia tensor: |I_ij - I_ji| <= sym_rtol max|I| and
   lambda_min(I) >= -psd_rtol max|lambda(I)| */
static const PetscReal sym_rtol = 1e-10;
static const PetscReal psd_rtol = 1e-10;

/* Local dofs of one bending plane: deflection w and rotation theta of both nodes, and the
   sign s with theta = s dw/dx (x-y plane: v, rz = +dv/dx; x-z plane: w, ry = -dw/dx). */
typedef struct {
  PetscInt  dof[4]; /* w0 theta0 w1 theta1 */
  PetscReal sign;
} BendingPlane;

static const BendingPlane plane_xy = {
  {1, 5, 7, 11},
  1.0
};
static const BendingPlane plane_xz = {
  {2, 4, 8, 10},
  -1.0
};

/* Scatter the 4x4 plane matrix P (in the theta = dw/dx convention) into the local 12x12 A,
   flipping the sign of the w-theta coupling entries for theta = -dw/dx */
static void AddPlane(const BendingPlane *pl, const PetscReal P[4][4], PetscReal A[])
{
  for (PetscInt i = 0; i < 4; i++)
    for (PetscInt j = 0; j < 4; j++) {
      const PetscReal s = ((i % 2) != (j % 2)) ? pl->sign : 1.0;

      A[pl->dof[i] * NDOF + pl->dof[j]] += s * P[i][j];
    }
}

/* 2x2 [c -c; -c c] (stiffness) or c [2 1; 1 2] (linear consistent mass) between local dofs i, j */
static void AddBar(PetscInt i, PetscInt j, PetscReal c, PetscBool mass, PetscReal A[])
{
  A[i * NDOF + i] += mass ? 2.0 * c : c;
  A[j * NDOF + j] += mass ? 2.0 * c : c;
  A[i * NDOF + j] += mass ? c : -c;
  A[j * NDOF + i] += mass ? c : -c;
}

/* Timoshenko bending stiffness of one plane (Przemieniecki 1968, Ch. 5), dofs w0 t0 w1 t1:
     EI / ((1 + Phi) L^3) [ 12     6L           -12   6L
                            6L     (4 + Phi)L^2  -6L   (2 - Phi)L^2
                           -12    -6L            12   -6L
                            6L     (2 - Phi)L^2  -6L   (4 + Phi)L^2 ] */
static void BendingStiffness(PetscReal EI, PetscReal L, PetscReal phi, PetscReal P[4][4])
{
  const PetscReal c = EI / ((1.0 + phi) * L * L * L);

  P[0][0] = 12.0 * c;
  P[0][1] = 6.0 * L * c;
  P[0][2] = -12.0 * c;
  P[0][3] = 6.0 * L * c;
  P[1][1] = (4.0 + phi) * L * L * c;
  P[1][2] = -6.0 * L * c;
  P[1][3] = (2.0 - phi) * L * L * c;
  P[2][2] = 12.0 * c;
  P[2][3] = -6.0 * L * c;
  P[3][3] = (4.0 + phi) * L * L * c;
  for (PetscInt i = 0; i < 4; i++)
    for (PetscInt j = 0; j < i; j++) P[i][j] = P[j][i];
}

/* Consistent bending mass of one plane (Przemieniecki 1968, Ch. 11), dofs w0 t0 w1 t1, from the
   static Timoshenko deflection shapes: translational rho A L/(1+Phi)^2 [...] plus rotary
   inertia rho I/((1+Phi)^2 L) [...]; at Phi = 0 these are rho A L/420 [156 22L 54 -13L; ...]
   and rho I/(30 L) [36 3L -36 3L; 3L 4L^2 -3L -L^2; ...]. */
static void BendingMass(PetscReal rhoA, PetscReal rhoI, PetscReal L, PetscReal phi, PetscReal P[4][4])
{
  const PetscReal f = 1.0 / ((1.0 + phi) * (1.0 + phi)), p2 = phi * phi, L2 = L * L;
  const PetscReal mt = rhoA * L * f, mr = rhoI / L * f;
  /* translational */
  const PetscReal t11 = 13.0 / 35.0 + 7.0 / 10.0 * phi + p2 / 3.0;
  const PetscReal t12 = (11.0 / 210.0 + 11.0 / 120.0 * phi + p2 / 24.0) * L;
  const PetscReal t13 = 9.0 / 70.0 + 3.0 / 10.0 * phi + p2 / 6.0;
  const PetscReal t14 = -(13.0 / 420.0 + 3.0 / 40.0 * phi + p2 / 24.0) * L;
  const PetscReal t22 = (1.0 / 105.0 + phi / 60.0 + p2 / 120.0) * L2;
  const PetscReal t24 = -(1.0 / 140.0 + phi / 60.0 + p2 / 120.0) * L2;
  /* rotary inertia */
  const PetscReal r11 = 6.0 / 5.0;
  const PetscReal r12 = (1.0 / 10.0 - phi / 2.0) * L;
  const PetscReal r22 = (2.0 / 15.0 + phi / 6.0 + p2 / 3.0) * L2;
  const PetscReal r24 = (-1.0 / 30.0 - phi / 6.0 + p2 / 6.0) * L2;

  P[0][0] = mt * t11 + mr * r11;
  P[0][1] = mt * t12 + mr * r12;
  P[0][2] = mt * t13 - mr * r11;
  P[0][3] = mt * t14 + mr * r12;
  P[1][1] = mt * t22 + mr * r22;
  P[1][2] = -mt * t14 - mr * r12;
  P[1][3] = mt * t24 + mr * r24;
  P[2][2] = mt * t11 + mr * r11;
  P[2][3] = -mt * t12 - mr * r12;
  P[3][3] = mt * t22 + mr * r22;
  for (PetscInt i = 0; i < 4; i++)
    for (PetscInt j = 0; j < i; j++) P[i][j] = P[j][i];
}

/* A_global = T^T A_local T with T = blockdiag(R, R, R, R): each 3x3 block becomes R^T A_ab R.
   The upper triangle is computed and mirrored, so the result is exactly symmetric. */
static void ToGlobal(const PetscReal R[3][3], const PetscReal Al[], PetscReal Ag[])
{
  for (PetscInt a = 0; a < 4; a++)
    for (PetscInt b = a; b < 4; b++) {
      PetscReal tmp[3][3];

      /* tmp = A_ab R */
      for (PetscInt k = 0; k < 3; k++)
        for (PetscInt j = 0; j < 3; j++) {
          PetscReal s = 0.0;
          for (PetscInt l = 0; l < 3; l++) s += Al[(3 * a + k) * NDOF + 3 * b + l] * R[l][j];
          tmp[k][j] = s;
        }
      for (PetscInt i = 0; i < 3; i++)
        for (PetscInt j = (a == b ? i : 0); j < 3; j++) {
          PetscReal s = 0.0;
          for (PetscInt k = 0; k < 3; k++) s += R[k][i] * tmp[k][j];
          Ag[(3 * a + i) * NDOF + 3 * b + j] = s;
          Ag[(3 * b + j) * NDOF + 3 * a + i] = s;
        }
    }
}

/* The local frame: R rows = local x (along the element), y, z in global components, L the length.
   Errors as documented for CmsElemBeamMatrices (zero length, v parallel to the axis). */
static PetscErrorCode BeamFrame(const PetscReal x[6], const CmsBeamSection *sec, PetscReal R[3][3], PetscReal *length)
{
  PetscReal d[3], L, scale = 0.0, vn, zn;

  PetscFunctionBeginUser;
  /* local x axis along the element */
  for (PetscInt i = 0; i < 3; i++) {
    d[i]  = x[3 + i] - x[i];
    scale = PetscMax(scale, PetscMax(PetscAbsReal(x[i]), PetscAbsReal(x[3 + i])));
  }
  L = PetscSqrtReal(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  PetscCheck(L > 0.0 && L > len_rtol * scale, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "zero-length beam element: nodes (%g, %g, %g) and (%g, %g, %g)", (double)x[0], (double)x[1], (double)x[2], (double)x[3], (double)x[4], (double)x[5]);
  for (PetscInt i = 0; i < 3; i++) R[0][i] = d[i] / L;
  /* local z = x cross v normalised, local y = z cross x */
  vn      = PetscSqrtReal(sec->v[0] * sec->v[0] + sec->v[1] * sec->v[1] + sec->v[2] * sec->v[2]);
  R[2][0] = R[0][1] * sec->v[2] - R[0][2] * sec->v[1];
  R[2][1] = R[0][2] * sec->v[0] - R[0][0] * sec->v[2];
  R[2][2] = R[0][0] * sec->v[1] - R[0][1] * sec->v[0];
  zn      = PetscSqrtReal(R[2][0] * R[2][0] + R[2][1] * R[2][1] + R[2][2] * R[2][2]);
  PetscCheck(vn > 0.0 && zn > par_rtol * vn, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "beam orientation vector v = (%g, %g, %g) is zero or parallel to the element axis (%g, %g, %g)", (double)sec->v[0], (double)sec->v[1], (double)sec->v[2], (double)R[0][0], (double)R[0][1], (double)R[0][2]);
  for (PetscInt i = 0; i < 3; i++) R[2][i] /= zn;
  R[1][0] = R[2][1] * R[0][2] - R[2][2] * R[0][1];
  R[1][1] = R[2][2] * R[0][0] - R[2][0] * R[0][2];
  R[1][2] = R[2][0] * R[0][1] - R[2][1] * R[0][0];
  *length = L;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode CmsElemBeamMatrices(const PetscReal x[6], const CmsMaterial *mat, const CmsBeamSection *sec, PetscReal Ke[], PetscReal Me[], PetscReal *length)
{
  PetscReal L, R[3][3], G, phi_y, phi_z;
  PetscReal Al[NDOF * NDOF], P[4][4];

  PetscFunctionBeginUser;
  PetscCheck(mat->E > 0.0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "beam: Young's modulus E = %g must be positive", (double)mat->E);
  PetscCheck(mat->nu > -1.0 && mat->nu < 0.5, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "beam: Poisson ratio nu = %g must lie in (-1, 0.5)", (double)mat->nu);
  PetscCheck(mat->rho >= 0.0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "beam: density rho = %g must be non-negative", (double)mat->rho);
  PetscCheck(sec->A > 0.0 && sec->Iy > 0.0 && sec->Iz > 0.0 && sec->J > 0.0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "beam section: A = %g, Iy = %g, Iz = %g, J = %g must all be positive", (double)sec->A, (double)sec->Iy, (double)sec->Iz, (double)sec->J);
  PetscCheck(sec->ky >= 0.0 && sec->kz >= 0.0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "beam section: shear correction factors ky = %g, kz = %g must be non-negative (0 = Euler-Bernoulli)", (double)sec->ky, (double)sec->kz);

  PetscCall(BeamFrame(x, sec, R, &L));
  if (length) *length = L;

  G = 0.5 * mat->E / (1.0 + mat->nu);
  /* shear flexibility per plane: x-y bending (Iz) shears along y (ky), x-z bending (Iy) along z (kz) */
  phi_y = sec->ky > 0.0 ? 12.0 * mat->E * sec->Iz / (sec->ky * G * sec->A * L * L) : 0.0;
  phi_z = sec->kz > 0.0 ? 12.0 * mat->E * sec->Iy / (sec->kz * G * sec->A * L * L) : 0.0;

  if (Ke) {
    PetscCall(PetscArrayzero(Al, NDOF * NDOF));
    AddBar(0, 6, mat->E * sec->A / L, PETSC_FALSE, Al);
    AddBar(3, 9, G * sec->J / L, PETSC_FALSE, Al);
    BendingStiffness(mat->E * sec->Iz, L, phi_y, P);
    AddPlane(&plane_xy, P, Al);
    BendingStiffness(mat->E * sec->Iy, L, phi_z, P);
    AddPlane(&plane_xz, P, Al);
    ToGlobal(R, Al, Ke);
  }
  if (Me) {
    const PetscReal rho = mat->rho;

    PetscCall(PetscArrayzero(Al, NDOF * NDOF));
    AddBar(0, 6, rho * sec->A * L / 6.0, PETSC_TRUE, Al);
    /* torsional inertia with the polar moment Ip = Iy + Iz */
    AddBar(3, 9, rho * (sec->Iy + sec->Iz) * L / 6.0, PETSC_TRUE, Al);
    BendingMass(rho * sec->A, rho * sec->Iz, L, phi_y, P);
    AddPlane(&plane_xy, P, Al);
    BendingMass(rho * sec->A, rho * sec->Iy, L, phi_z, P);
    AddPlane(&plane_xz, P, Al);
    ToGlobal(R, Al, Me);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode CmsElemPointMass(PetscReal m, const PetscReal inertia[9], const PetscReal offset[3], PetscReal Me[])
{
  PetscReal Is[9] = {0.0};

  PetscFunctionBeginUser;
  PetscCheck(m >= 0.0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "point mass m = %g must be non-negative", (double)m);
  if (inertia) {
    PetscReal    imax = 0.0, a[9], ev[3], work[64], emax;
    PetscBLASInt n = 3, lwork = 64, info;

    for (PetscInt k = 0; k < 9; k++) imax = PetscMax(imax, PetscAbsReal(inertia[k]));
    for (PetscInt i = 0; i < 3; i++)
      for (PetscInt j = i + 1; j < 3; j++)
        PetscCheck(PetscAbsReal(inertia[3 * i + j] - inertia[3 * j + i]) <= sym_rtol * imax, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "point mass inertia tensor is not symmetric: inertia[%" PetscInt_FMT "][%" PetscInt_FMT "] = %g, inertia[%" PetscInt_FMT "][%" PetscInt_FMT "] = %g", i, j, (double)inertia[3 * i + j], j, i, (double)inertia[3 * j + i]);
    /* exactly symmetric copy (the mean of the two triangles) */
    for (PetscInt i = 0; i < 3; i++)
      for (PetscInt j = 0; j < 3; j++) Is[3 * i + j] = 0.5 * (inertia[3 * i + j] + inertia[3 * j + i]);
    /* positive semi-definite: smallest principal moment >= -psd_rtol times the largest */
    PetscCall(PetscArraycpy(a, Is, 9));
    LAPACKsyev_("N", "U", &n, a, &n, ev, work, &lwork, &info);
    PetscCheck(info == 0, PETSC_COMM_SELF, PETSC_ERR_LIB, "dsyev failed on the point mass inertia tensor: info %d", (int)info);
    emax = PetscMax(PetscAbsReal(ev[0]), PetscAbsReal(ev[2]));
    PetscCheck(ev[0] >= -psd_rtol * emax, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "point mass inertia tensor is not positive semi-definite: principal moments %g, %g, %g", (double)ev[0], (double)ev[1], (double)ev[2]);
  }
  PetscCall(PetscArrayzero(Me, 36));
  for (PetscInt i = 0; i < 3; i++) {
    Me[i * 6 + i] = m;
    for (PetscInt j = 0; j < 3; j++) Me[(3 + i) * 6 + 3 + j] = Is[3 * i + j];
  }
  if (offset) {
    /* the mass centre at x_node + r moves rigidly with the node: u_c = u + theta x r = T q,
       T = [I, -[r]x; 0, I]; M = T^T blockdiag(m I, I_c) T = [m I, -m [r]x; m [r]x, I_c + m (|r|^2 I - r r^T)]
       (the parallel-axis theorem in the rotation block) */
    const PetscReal *r  = offset, rr = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    const PetscReal  R[9] = {0, -r[2], r[1], r[2], 0, -r[0], -r[1], r[0], 0}; /* [r]x */
    for (PetscInt k = 0; k < 3; k++) PetscCheck(PetscIsNormalReal(r[k] + 1), PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "point mass offset component %" PetscInt_FMT " is not a finite number", k + 1);
    for (PetscInt i = 0; i < 3; i++)
      for (PetscInt j = 0; j < 3; j++) {
        Me[i * 6 + 3 + j] = -m * R[3 * i + j];
        Me[(3 + i) * 6 + j] = m * R[3 * i + j];
        Me[(3 + i) * 6 + 3 + j] += m * ((i == j ? rr : 0) - r[i] * r[j]);
      }
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode CmsElemBeamSectionForces(const PetscReal x[6], const CmsMaterial *mat, const CmsBeamSection *sec, const PetscReal u[12], PetscReal F[12])
{
  PetscReal Ke[NDOF * NDOF], R[3][3], L, f[NDOF];

  PetscFunctionBeginUser;
  PetscCall(CmsElemBeamMatrices(x, mat, sec, Ke, NULL, NULL));
  PetscCall(BeamFrame(x, sec, R, &L));
  /* the end forces and moments the nodes exert on the element, f = Ke u (global) */
  for (PetscInt i = 0; i < NDOF; i++) {
    f[i] = 0.0;
    for (PetscInt j = 0; j < NDOF; j++) f[i] += Ke[i * NDOF + j] * u[j];
  }
  /* in local axes; the section resultant on the face of outward normal +x is the end load at
     node 1 and minus the end load at node 0 (tension, and moments by the right-hand rule about
     the local axes, positive) */
  for (PetscInt a = 0; a < 2; a++)
    for (PetscInt b = 0; b < 2; b++)
      for (PetscInt i = 0; i < 3; i++) {
        PetscReal v = 0.0;
        for (PetscInt k = 0; k < 3; k++) v += R[i][k] * f[6 * a + 3 * b + k];
        F[6 * a + (b ? 3 : 0) + i] = a ? v : -v;
      }
  /* order (N, Vy, Vz, T, My, Mz) per node */
  PetscFunctionReturn(PETSC_SUCCESS);
}

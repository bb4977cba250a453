/* Craig-Chang (Craig and Chang, AIAA 77-405; docs/theory/craig-chang.md): rigid-body modes,
   free-interface normal modes and residual inertia-relief attachment modes, from ONE
   factorization of A = K - sigma M (sigma < 0 small: K of a free part is singular and is never
   factored).

   Attachment mode of boundary DOF j:  psi_j = G_r e_j,  G_r = P^T K^+ P - Phi_e Lambda_e^{-1} Phi_e^T,
   P = I - M Phi_r Phi_r^T (inertia relief), K^+ the elastic flexibility. With D = [Phi_r Phi_e]
   (M-orthonormal) and Q = I - M D D^T, G_r f is the solution y of K y = Q f that is M-orthogonal
   to D: the flexibility of the modes not retained. It is obtained exactly with the shifted factor
   by the fixed point  y <- Q^T A^{-1} (Q f - sigma M y)  (A y = K y - sigma M y), which contracts
   by |sigma| / (lambda_{nm+1} + |sigma|) per step: the retained modes, the slowest components,
   are not iterated on. Where |sigma| is not small against the retained eigenvalues (a very soft
   material next to a stiff one sets the automatic shift), A is factored once more with
   sigma' = -lambda_nm / 10 for this iteration. */
#include "flexcms/private/reduceimpl.h"

#define MECHANISM_MSG "cc: the part has zero-energy deformation modes besides its %" PetscInt_FMT " rigid-body modes (a mechanism, e.g. pieces joined by a single node or edge, or loose elements): the residual flexibility does not exist; fix the mesh, or declare the zero modes with -cms_max_rigid"

typedef struct {
  PetscReal shift_rel;       /* sigma = -shift_rel * mean(diag K / diag M) */
  PetscReal rigid_check_tol; /* a geometric motion is rigid if ||K phi|| <= tol ||K|| ||phi|| */
  PetscBool refactor;        /* a second factorization where the shift is large against the retained eigenvalues */
  PetscInt  attach_its;      /* iterations of the deflated flexibility solves (result) */
} CmsReduction_CC;

/* The work of one computation, released on success and on the error paths alike. */
typedef struct {
  PetscInt       n, N, nb, nbl, rstart, bstart;
  PetscInt       nrig, nm;   /* rigid (and declared zero) modes, elastic free-interface modes */
  PetscBool      zero_found; /* the zero modes were sought already (NullSpaceModes) */
  PetscReal      sigma;      /* the shift of the factor in use */
  Mat            A;          /* K - sigma M */
  Mat            Phir, Ve;   /* rigid and elastic modes */
  Mat            D, MD;      /* [Phi_r Phi_e] and M D */
  Mat            Y;          /* attachment modes */
  CmsEigenResult eig, ee;    /* the eigensolve, and its elastic part (a view into eig but V = Ve) */
} Work;

static PetscErrorCode WorkDestroy(Work *w)
{
  PetscFunctionBeginUser;
  PetscCall(CmsEigenResultDestroy(&w->eig));
  PetscCall(MatDestroy(&w->A));
  PetscCall(MatDestroy(&w->Phir));
  PetscCall(MatDestroy(&w->Ve));
  PetscCall(MatDestroy(&w->D));
  PetscCall(MatDestroy(&w->MD));
  PetscCall(MatDestroy(&w->Y));
  PetscFunctionReturn(0);
}

static PetscErrorCode CmsReductionSetFromOptions_CC(CmsReduction red, PetscOptionItems *PetscOptionsObject)
{
  CmsReduction_CC *ctx  = (CmsReduction_CC *)red->data;
  MPI_Comm         comm = PetscObjectComm((PetscObject)red);

  PetscFunctionBeginUser;
  PetscOptionsHeadBegin(PetscOptionsObject, "Craig-Chang (-cms_method cc)");
  PetscCall(PetscOptionsReal("-cc_shift_rel", "Shift sigma = -shift_rel * mean(diag K / diag M) of the factorization K - sigma M", NULL, ctx->shift_rel, &ctx->shift_rel, NULL));
  PetscCall(PetscOptionsReal("-cc_rigid_check_tol", "A geometric rigid motion is a rigid-body mode if ||K phi|| <= tol ||K|| ||phi||", NULL, ctx->rigid_check_tol, &ctx->rigid_check_tol, NULL));
  PetscCall(PetscOptionsBool("-cc_refactor", "Factor K - sigma' M once more (sigma' = -lambda_nm / 10) when the shift is large against the retained eigenvalues", NULL, ctx->refactor, &ctx->refactor, NULL));
  PetscOptionsHeadEnd();
  PetscCheck(ctx->shift_rel > 0, comm, PETSC_ERR_USER_INPUT, "-cms_cc_shift_rel %g must be positive", (double)ctx->shift_rel);
  PetscCheck(ctx->rigid_check_tol > 0 && ctx->rigid_check_tol < 1, comm, PETSC_ERR_USER_INPUT, "-cms_cc_rigid_check_tol %g must lie in (0, 1)", (double)ctx->rigid_check_tol);
  PetscFunctionReturn(0);
}

static PetscErrorCode CmsReductionSetUp_CC(CmsReduction red)
{
  MPI_Comm comm = PetscObjectComm((PetscObject)red);
  PetscInt nb;

  PetscFunctionBeginUser;
  PetscCheck(red->is_b, comm, PETSC_ERR_USER_INPUT, "-cms_method cc needs boundary DOF: give -interface group,...");
  PetscCall(ISGetSize(red->is_b, &nb));
  PetscCheck(nb > 0, comm, PETSC_ERR_USER_INPUT, "-cms_method cc needs boundary DOF: the -interface groups give none");
  PetscFunctionReturn(0);
}

/* Rows of the dense V at the boundary equations, as a replicated k x nb array (column-major). */
static PetscErrorCode BoundaryRows(Mat V, IS is_b, PetscInt rstart, PetscInt bstart, PetscInt nb, PetscReal **C)
{
  const PetscScalar *v;
  const PetscInt    *ib;
  PetscInt           k, nbl, ld;

  PetscFunctionBeginUser;
  PetscCall(MatGetSize(V, NULL, &k));
  PetscCall(PetscCalloc1(PetscMax(k * nb, 1), C));
  PetscCall(ISGetLocalSize(is_b, &nbl));
  PetscCall(ISGetIndices(is_b, &ib));
  PetscCall(MatDenseGetLDA(V, &ld));
  PetscCall(MatDenseGetArrayRead(V, &v));
  for (PetscInt q = 0; q < nbl; q++)
    for (PetscInt r = 0; r < k; r++) (*C)[r + (bstart + q) * k] = v[(ib[q] - rstart) + r * ld];
  PetscCall(MatDenseRestoreArrayRead(V, &v));
  PetscCall(ISRestoreIndices(is_b, &ib));
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, *C, (PetscMPIInt)(k * nb), MPIU_REAL, MPIU_SUM, PetscObjectComm((PetscObject)V)));
  PetscFunctionReturn(0);
}

/* out = [parts[0] parts[1] ...] (dense, n local rows of N; NULL parts and parts without columns
   skipped). */
static PetscErrorCode ConcatColumns(MPI_Comm comm, PetscInt n, PetscInt N, PetscInt np, Mat parts[], Mat *out)
{
  PetscInt nc = 0, off = 0;

  PetscFunctionBeginUser;
  for (PetscInt p = 0; p < np; p++) {
    PetscInt c = 0;
    if (parts[p]) PetscCall(MatGetSize(parts[p], NULL, &c));
    nc += c;
  }
  PetscCall(MatCreateDense(comm, n, PETSC_DECIDE, N, nc, NULL, out));
  for (PetscInt p = 0; p < np; p++) {
    PetscInt c = 0;
    Mat      sub;
    if (parts[p]) PetscCall(MatGetSize(parts[p], NULL, &c));
    if (!c) continue;
    PetscCall(MatDenseGetSubMatrix(*out, PETSC_DECIDE, PETSC_DECIDE, off, off + c, &sub));
    PetscCall(MatCopy(parts[p], sub, SAME_NONZERO_PATTERN));
    PetscCall(MatDenseRestoreSubMatrix(*out, &sub));
    off += c;
  }
  PetscFunctionReturn(0);
}

/* The free-interface modes: the elastic modes of the shifted problem with the rigid ones
   deflated. With -cms_max_rigid above the rigid count, zero modes beyond the rigid ones (declared
   mechanisms) are found here and join the rigid modes for the inertia relief; an undeclared zero
   mode among the retained ones is a mechanism (the flexibility does not exist). The EPS stays, so
   that the shared KSP stays set up for the attachment solves. */
static PetscErrorCode FreeInterfaceModes(CmsReduction red, Work *w)
{
  MPI_Comm  comm  = PetscObjectComm((PetscObject)red);
  PetscInt  extra = w->zero_found ? 0 : PetscMax(0, red->max_rigid - w->nrig), nz = 0, nm = w->nm;
  PetscBool mechanism;

  PetscFunctionBeginUser;
  if (nm + extra > 0) {
    Mat       D = NULL;
    PetscReal thr;
    if (w->nrig) PetscCall(MatDenseGetSubMatrix(w->Phir, PETSC_DECIDE, PETSC_DECIDE, 0, w->nrig, &D));
    PetscCall(CmsEigenSetProblem(red->eps, red->factor, red->M, w->sigma, nm + extra, D));
    if (w->nrig) PetscCall(MatDenseRestoreSubMatrix(w->Phir, &D));
    PetscCall(CmsEigenSolve(red->eps, &w->eig));
    PetscCall(CmsDenseFixSigns(w->eig.V, red->sign_w, NULL));
    thr = PetscMax(red->rigid_tol * red->rigid_tol * w->eig.lambda[w->eig.nconv - 1], 1e-6 * PetscAbsReal(w->sigma));
    while (nz < extra && w->eig.lambda[nz] <= thr) nz++;
  }
  if (nz) { /* Phir <- [Phir, mechanism modes] */
    Mat parts[2] = {w->Phir, NULL}, P2;
    PetscCall(MatDenseGetSubMatrix(w->eig.V, PETSC_DECIDE, PETSC_DECIDE, 0, nz, &parts[1]));
    PetscCall(ConcatColumns(comm, w->n, w->N, 2, parts, &P2));
    PetscCall(MatDenseRestoreSubMatrix(w->eig.V, &parts[1]));
    PetscCall(MatDestroy(&w->Phir));
    w->Phir = P2;
    PetscCall(CmsProgress(comm, "cc: %" PetscInt_FMT " declared zero-energy (mechanism) mode(s) join the %" PetscInt_FMT " rigid-body modes", nz, w->nrig));
    w->nrig += nz;
  }
  if (nm > 0) { /* the nm elastic free-interface modes follow the zero ones */
    Mat src;
    PetscCall(MatDenseGetSubMatrix(w->eig.V, PETSC_DECIDE, PETSC_DECIDE, nz, nz + nm, &src));
    PetscCall(ConcatColumns(comm, w->n, w->N, 1, &src, &w->Ve));
    PetscCall(MatDenseRestoreSubMatrix(w->eig.V, &src));
    w->ee.V      = w->Ve;
    w->ee.lambda = w->eig.lambda + nz;
    w->ee.resid  = w->eig.resid + nz;
    w->ee.nconv  = nm;
    w->ee.its    = w->eig.its;
  }
  mechanism = (PetscBool)(nm > 0 && w->ee.lambda[0] <= PetscMax(red->rigid_tol * red->rigid_tol * w->ee.lambda[nm - 1], 1e-6 * PetscAbsReal(w->sigma)));
  PetscCheck(!mechanism, comm, PETSC_ERR_USER_INPUT, MECHANISM_MSG, w->nrig);
  PetscFunctionReturn(0);
}

/* Without geometric motions (a model from assembled matrices without coordinates: red->R is NULL)
   the rigid modes are the eigensolver's zero modes, accurate to its tolerance against the shift:
   a zero mode x carries elastic components of relative size about tol |sigma| / lambda_e, which
   the inertia relief Q = I - M D D^T then leaves in the loads, and the flexibility iteration
   amplifies by lambda_e / |sigma|. Two steps of inverse iteration with the shifted factor,
   x <- A^{-1} M x, damp them by |sigma| / (lambda_e + |sigma|) each (the zero modes stay:
   A^{-1} M x = x / |sigma| for K x = 0); the block is M-orthonormalized again and the elastic
   modes are made M-orthogonal to it. With geometric motions (every mesh) nothing changes. */
static PetscErrorCode PolishZeroModes(CmsReduction red, Work *w)
{
  PetscInt   k = w->nrig;
  Mat        MX, Y;
  PetscReal *G, *s;

  PetscFunctionBeginUser;
  if (red->R || !k) PetscFunctionReturn(0);
  for (PetscInt it = 0; it < 2; it++) {
    PetscCall(CmsMatMatMult(red->M, w->Phir, MAT_INITIAL_MATRIX, &MX));
    PetscCall(MatDuplicate(w->Phir, MAT_DO_NOT_COPY_VALUES, &Y));
    PetscCall(CmsFactorMatSolve(red->factor, MX, Y, red->block_size, NULL));
    PetscCall(MatDestroy(&MX));
    PetscCall(MatDestroy(&w->Phir));
    w->Phir = Y;
  }
  /* X <- X U diag(s)^{-1/2} with X^T M X = U diag(s) U^T */
  PetscCall(PetscMalloc2(k * k, &G, k, &s));
  PetscCall(CmsMatMatMult(red->M, w->Phir, MAT_INITIAL_MATRIX, &MX));
  PetscCall(CmsDenseLocalGram(w->Phir, MX, G));
  PetscCall(MatDestroy(&MX));
  CmsDenseSymmetrize(k, G);
  PetscCall(CmsDenseSymEig(k, G, s));
  PetscCheck(s[0] > 0, PetscObjectComm((PetscObject)red), PETSC_ERR_NOT_CONVERGED, "cc: the zero-energy modes lost their independence in the inverse iteration");
  for (PetscInt j = 0; j < k; j++)
    for (PetscInt i = 0; i < k; i++) G[i + j * k] /= PetscSqrtReal(s[j]);
  PetscCall(MatDuplicate(w->Phir, MAT_DO_NOT_COPY_VALUES, &Y));
  PetscCall(CmsDenseAddProduct(Y, 0.0, 1.0, w->Phir, G));
  PetscCall(MatDestroy(&w->Phir));
  w->Phir = Y;
  PetscCall(CmsDenseFixSigns(w->Phir, red->sign_w, NULL));
  PetscCall(PetscFree2(G, s));
  PetscFunctionReturn(0);
}

/* Without geometric motions: the rigid modes as the null space of K, the zero modes among the
   -cms_max_rigid lowest of the shifted problem (the threshold of FreeInterfaceModes), polished;
   the free-interface modes are then computed with them deflated, as with geometric ones. */
static PetscErrorCode NullSpaceModes(CmsReduction red, Work *w)
{
  CmsEigenResult z;
  PetscInt       nz = 0;
  PetscReal      thr;

  PetscFunctionBeginUser;
  if (red->R || red->max_rigid <= 0) PetscFunctionReturn(0);
  PetscCall(PetscMemzero(&z, sizeof(z)));
  PetscCall(CmsEigenSetProblem(red->eps, red->factor, red->M, w->sigma, red->max_rigid, NULL));
  PetscCall(CmsEigenSolve(red->eps, &z));
  thr = PetscMax(red->rigid_tol * red->rigid_tol * z.lambda[z.nconv - 1], 1e-6 * PetscAbsReal(w->sigma));
  while (nz < z.nconv && z.lambda[nz] <= thr) nz++;
  if (nz) {
    Mat src;
    PetscCall(MatDenseGetSubMatrix(z.V, PETSC_DECIDE, PETSC_DECIDE, 0, nz, &src));
    PetscCall(ConcatColumns(PetscObjectComm((PetscObject)red), w->n, w->N, 1, &src, &w->Phir));
    PetscCall(MatDenseRestoreSubMatrix(z.V, &src));
    w->nrig = nz;
    PetscCall(PolishZeroModes(red, w));
  }
  PetscCall(CmsEigenResultDestroy(&z));
  w->zero_found = PETSC_TRUE;
  PetscCall(CmsProgress(PetscObjectComm((PetscObject)red), "cc: %" PetscInt_FMT " rigid-body mode(s) as the null space of K (no geometric rigid motions: the model has no node positions)", nz));
  PetscFunctionReturn(0);
}

/* The iteration contracts by at most q = |sigma| / (lambda_nm + |sigma|) per step; above 1/2
   (more than about 50 steps) a second factorization with sigma' = -lambda_nm / 10 (q < 0.1) costs
   less than the steps it saves (the shift stays above 1e-5 |sigma|, i.e. far above the round-off
   of K's null space). It replaces the first one, which the eigensolver is done with (and the EPS
   with it), so that the two factors are never held at once; the attachment iteration uses sigma'
   from here on. */
static PetscErrorCode Refactor(CmsReduction red, Work *w)
{
  CmsReduction_CC *ctx = (CmsReduction_CC *)red->data;
  PetscReal        lref, q, s2;

  PetscFunctionBeginUser;
  if (!(w->nm > 0 && ctx->refactor)) PetscFunctionReturn(0);
  lref = w->ee.lambda[w->nm - 1];
  q    = PetscAbsReal(w->sigma) / (lref + PetscAbsReal(w->sigma));
  s2   = -PetscMax(0.1 * lref, 1e-5 * PetscAbsReal(w->sigma));
  if (!(q > 0.5 && s2 > w->sigma)) PetscFunctionReturn(0);
  PetscCall(CmsProgress(PetscObjectComm((PetscObject)red), "cc: the shift %g is large against the retained eigenvalues (lambda_%" PetscInt_FMT " = %g): the flexibility iteration would contract by %.3f per step; K - sigma' M factored again with sigma' = %g", (double)w->sigma, w->nm, (double)lref, (double)q, (double)s2));
  PetscCall(EPSDestroy(&red->eps));
  PetscCall(MatDestroy(&w->A));
  PetscCall(CmsReductionFactorAt(red, s2, &w->A));
  w->sigma = s2;
  PetscFunctionReturn(0);
}

/* F = Q E = E - M D D[b,:]^T: the unit loads of the boundary DOFs, inertia-relieved. */
static PetscErrorCode AttachmentLoads(CmsReduction red, Work *w, Mat *F)
{
  const PetscInt *ib;

  PetscFunctionBeginUser;
  PetscCall(MatCreateDense(PetscObjectComm((PetscObject)red), w->n, PETSC_DECIDE, w->N, w->nb, NULL, F));
  PetscCall(MatZeroEntries(*F));
  PetscCall(ISGetIndices(red->is_b, &ib));
  for (PetscInt q = 0; q < w->nbl; q++) PetscCall(MatSetValue(*F, ib[q], w->bstart + q, 1.0, INSERT_VALUES));
  PetscCall(ISRestoreIndices(red->is_b, &ib));
  PetscCall(MatAssemblyBegin(*F, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(*F, MAT_FINAL_ASSEMBLY));
  if (w->D) {
    PetscReal *C;
    PetscCall(BoundaryRows(w->D, red->is_b, w->rstart, w->bstart, w->nb, &C));
    PetscCall(CmsDenseAddProduct(*F, 1.0, -1.0, w->MD, C));
    PetscCall(PetscFree(C));
  }
  PetscFunctionReturn(0);
}

/* The residual inertia-relief attachment modes by the fixed point of the file header. */
static PetscErrorCode AttachmentModes(CmsReduction red, Work *w)
{
  CmsReduction_CC *ctx  = (CmsReduction_CC *)red->data;
  MPI_Comm         comm = PetscObjectComm((PetscObject)red);
  Mat              F, Ynew, MY = NULL;
  PetscBool        mechanism = PETSC_FALSE;
  PetscReal        diff      = 0;
  PetscInt         its;

  PetscFunctionBeginUser;
  PetscCall(AttachmentLoads(red, w, &F));
  PetscCall(MatDuplicate(F, MAT_DO_NOT_COPY_VALUES, &w->Y));
  PetscCall(MatDuplicate(F, MAT_DO_NOT_COPY_VALUES, &Ynew));
  PetscCall(CmsFactorMatSolve(red->factor, F, w->Y, red->block_size, "attachment modes"));
  if (w->D) PetscCall(CmsDenseProjectOut(w->Y, w->D, w->MD, NULL));
  for (its = 1; its <= 100; its++) {
    PetscReal ny, prev = diff;
    PetscCall(CmsMatMatMult(red->M, w->Y, MY ? MAT_REUSE_MATRIX : MAT_INITIAL_MATRIX, &MY));
    PetscCall(MatAYPX(MY, -w->sigma, F, SAME_NONZERO_PATTERN)); /* MY <- F - sigma M Y */
    PetscCall(CmsFactorMatSolve(red->factor, MY, Ynew, red->block_size, NULL));
    if (w->D) PetscCall(CmsDenseProjectOut(Ynew, w->D, w->MD, NULL));
    PetscCall(MatAXPY(w->Y, -1.0, Ynew, SAME_NONZERO_PATTERN));
    PetscCall(MatNorm(w->Y, NORM_FROBENIUS, &diff));
    PetscCall(MatNorm(Ynew, NORM_FROBENIUS, &ny));
    PetscCall(MatCopy(Ynew, w->Y, SAME_NONZERO_PATTERN));
    diff /= ny;
    if (diff < 1e-14) break;
    /* no contraction: K has a null direction beyond the rigid modes (a mechanism) */
    if (its >= 4 && diff >= 0.9 * prev) {
      mechanism = PETSC_TRUE;
      break;
    }
  }
  PetscCall(MatDestroy(&MY));
  PetscCall(MatDestroy(&Ynew));
  PetscCall(MatDestroy(&F));
  PetscCheck(!mechanism, comm, PETSC_ERR_USER_INPUT, MECHANISM_MSG, w->nrig);
  PetscCheck(diff < 1e-10, comm, PETSC_ERR_NOT_CONVERGED, "cc: the deflated flexibility iteration did not converge (relative change %g after %" PetscInt_FMT " iterations): the shift is too large for this part; lower -cms_cc_shift_rel", (double)diff, its);
  ctx->attach_its = PetscMin(its, 100); /* its is 101 when the loop ran out */
  PetscCall(CmsProgress(comm, "attachment modes: flexibility converged in %" PetscInt_FMT " iterations (relative change %.1e)", its, (double)diff));
  PetscFunctionReturn(0);
}

static PetscErrorCode ComputeBasis(CmsReduction red, Work *w)
{
  CmsReduction_CC *ctx  = (CmsReduction_CC *)red->data;
  MPI_Comm         comm = PetscObjectComm((PetscObject)red);

  PetscFunctionBeginUser;
  PetscCall(CmsReductionAutoShift(red, ctx->shift_rel, &red->shift));
  PetscCall(CmsReductionFactorAt(red, red->shift, &w->A));
  w->sigma = red->shift;

  PetscCall(CmsLogStagePush(CMS_STAGE_EIGEN));
  PetscCall(CmsReductionRigidModes(red, ctx->rigid_check_tol, &w->Phir, &w->nrig));
  PetscCall(NullSpaceModes(red, w));
  w->nm = red->nmodes;
  PetscCall(CmsReductionModesBelowFmax(red, red->K, red->M, w->nrig, &w->nm));
  if (!(w->nm + w->nrig + w->nb <= w->N)) {
    char src[128];
    PetscCall(CmsReductionModesSource(red, src, sizeof(src)));
    SETERRQ(comm, PETSC_ERR_USER_INPUT, "%s: %" PetscInt_FMT " elastic + %" PetscInt_FMT " rigid modes + %" PetscInt_FMT " boundary DOF exceed the %" PetscInt_FMT " free DOF", src, w->nm, w->nrig, w->nb, w->N);
  }
  PetscCall(FreeInterfaceModes(red, w));
  PetscCall(CmsLogStagePop());

  if (w->nrig + w->nm) { /* D = [Phi_r Phi_e], M D */
    Mat parts[2] = {w->Phir, w->Ve};
    PetscCall(ConcatColumns(comm, w->n, w->N, 2, parts, &w->D));
    PetscCall(CmsMatMatMult(red->M, w->D, MAT_INITIAL_MATRIX, &w->MD));
  }
  PetscCall(Refactor(red, w));
  PetscCall(CmsLogStagePush(CMS_STAGE_CONSTRAINT));
  PetscCall(AttachmentModes(red, w));
  PetscCall(CmsLogStagePop());
  PetscCall(CmsReductionReleaseSolvers(red));

  /* T = [Phi_r | Phi_e | Psi] */
  PetscCall(CmsReductionRecordRaw(red, w->nb, w->nrig + w->nm + w->nb, w->nrig, w->nm > 0 ? &w->ee : NULL));
  for (PetscInt j = 0; j < red->nr; j++) red->raw_kind[j] = j < w->nrig ? CMS_RAW_RIGID : (j < w->nrig + w->nm ? CMS_RAW_NORMAL : CMS_RAW_ATTACHMENT);
  PetscCall(MatDestroy(&red->T));
  {
    Mat parts[3] = {w->Phir, w->Ve, w->Y};
    PetscCall(ConcatColumns(comm, w->n, w->N, 3, parts, &red->T));
  }
  PetscCall(PetscObjectSetName((PetscObject)red->T, "cms_basis"));
  PetscFunctionReturn(0);
}

static PetscErrorCode CmsReductionComputeBasis_CC(CmsReduction red)
{
  Work           w;
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(&w, sizeof(w)));
  PetscCall(MatGetSize(red->K, &w.N, NULL));
  PetscCall(MatGetLocalSize(red->K, &w.n, NULL));
  PetscCall(MatGetOwnershipRange(red->K, &w.rstart, NULL));
  PetscCall(ISGetSize(red->is_b, &w.nb));
  PetscCall(ISGetLocalSize(red->is_b, &w.nbl));
  PetscCall(CmsExclusiveScan(PetscObjectComm((PetscObject)red), w.nbl, &w.bstart));
  ierr = ComputeBasis(red, &w);
  if (ierr) PetscCall(CmsReductionReleaseSolvers(red)); /* everything released before reporting */
  PetscCall(WorkDestroy(&w));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

static PetscErrorCode CmsReductionView_CC(CmsReduction red, PetscViewer viewer)
{
  CmsReduction_CC *ctx = (CmsReduction_CC *)red->data;

  PetscFunctionBeginUser;
  if (ctx->attach_its > 0) PetscCall(PetscViewerASCIIPrintf(viewer, "attachment modes: flexibility converged in %" PetscInt_FMT " iterations\n", ctx->attach_its));
  PetscFunctionReturn(0);
}

static PetscErrorCode CmsReductionDestroy_CC(CmsReduction red)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree(red->data));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsReductionCreate_CC(CmsReduction red)
{
  CmsReduction_CC *ctx;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&ctx));
  ctx->shift_rel           = 1e-8;
  ctx->rigid_check_tol     = 1e-8;
  ctx->refactor            = PETSC_TRUE;
  red->data                = ctx;
  red->ops->setfromoptions = CmsReductionSetFromOptions_CC;
  red->ops->setup          = CmsReductionSetUp_CC;
  red->ops->computebasis   = CmsReductionComputeBasis_CC;
  red->ops->view           = CmsReductionView_CC;
  red->ops->destroy        = CmsReductionDestroy_CC;
  red->factors             = PETSC_TRUE;
  red->eig_prefix          = "free_"; /* free-interface modes */
  PetscFunctionReturn(0);
}

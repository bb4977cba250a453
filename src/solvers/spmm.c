/* Sparse (AIJ) times dense products Y = A X for the many-column blocks of the reduction.
   PETSc 3.18's MatMatMult for AIJ x dense makes one pass over A per column (about 2 GFlop/s
   here); this kernel makes one pass per chunk of CMS_SPMM_CHUNK columns on a row-major copy
   of the chunk, so each nonzero of A is used for the whole chunk from registers and cache.
   The ghost rows of X (columns of the off-diagonal block) come by one PetscSF broadcast of
   whole rows per chunk. The SF is cached on A. */
#include "flexcms.h"
#include <petscsf.h>

#define CMS_SPMM_CHUNK 16

static PetscLogEvent CMS_EVENT_SPMM = 0;

typedef struct {
  PetscSF  sf;     /* roots: this rank's rows of X; leaves: the ghost rows of Ao's columns */
  PetscInt nghost; /* columns of Ao */
} SpmmCtx;

static PetscErrorCode SpmmCtxDestroy(void *ptr)
{
  SpmmCtx *ctx = (SpmmCtx *)ptr;

  PetscFunctionBeginUser;
  PetscCall(PetscSFDestroy(&ctx->sf));
  PetscCall(PetscFree(ctx));
  PetscFunctionReturn(0);
}

static PetscErrorCode SpmmGetCtx(Mat A, Mat Ao, const PetscInt garray[], SpmmCtx **out)
{
  PetscContainer c;
  SpmmCtx       *ctx;
  PetscLayout    cmap;

  PetscFunctionBeginUser;
  PetscCall(PetscObjectQuery((PetscObject)A, "CmsSpmmCtx", (PetscObject *)&c));
  if (c) {
    PetscCall(PetscContainerGetPointer(c, (void **)out));
    PetscFunctionReturn(0);
  }
  PetscCall(PetscNew(&ctx));
  PetscCall(MatGetSize(Ao, NULL, &ctx->nghost));
  PetscCall(MatGetLayouts(A, NULL, &cmap));
  PetscCall(PetscSFCreate(PetscObjectComm((PetscObject)A), &ctx->sf));
  PetscCall(PetscSFSetGraphLayout(ctx->sf, cmap, ctx->nghost, NULL, PETSC_COPY_VALUES, garray));
  PetscCall(PetscSFSetUp(ctx->sf));
  PetscCall(PetscContainerCreate(PETSC_COMM_SELF, &c));
  PetscCall(PetscContainerSetPointer(c, ctx));
  PetscCall(PetscContainerSetUserDestroy(c, SpmmCtxDestroy));
  PetscCall(PetscObjectCompose((PetscObject)A, "CmsSpmmCtx", (PetscObject)c));
  PetscCall(PetscContainerDestroy(&c));
  *out = ctx;
  PetscFunctionReturn(0);
}

/* y[i][0:W] (+)= sum_k a_ik x[j_k][0:W] over the rows of one CSR block; x, y row-major with row
   length W. A row of y is held in W/4 vector registers (GCC vector extensions: written out
   because GCC leaves the plain loop scalar for W = 8); three widths so that narrow blocks do
   not pay for 16 columns. Clones for x86-64-v3 (AVX2 + FMA), chosen at run time. */
typedef double CmsV4 __attribute__((vector_size(32), aligned(8)));
#define CMS_CSR_CHUNK(W) \
  __attribute__((target_clones("arch=x86-64-v3", "default"))) static void CsrChunk##W(PetscInt m, const PetscInt ia[], const PetscInt ja[], const PetscScalar aa[], const PetscScalar *x, PetscScalar *y, PetscBool add) \
  { \
    for (PetscInt i = 0; i < m; i++) { \
      CmsV4 acc[W / 4]; \
      for (PetscInt c = 0; c < W / 4; c++) acc[c] = add ? *(const CmsV4 *)&y[i * W + 4 * c] : (CmsV4){0, 0, 0, 0}; \
      for (PetscInt k = ia[i]; k < ia[i + 1]; k++) { \
        const PetscScalar  a  = aa[k]; \
        const PetscScalar *xr = &x[ja[k] * W]; \
        for (PetscInt c = 0; c < W / 4; c++) acc[c] += a * *(const CmsV4 *)&xr[4 * c]; \
      } \
      for (PetscInt c = 0; c < W / 4; c++) *(CmsV4 *)&y[i * W + 4 * c] = acc[c]; \
    } \
  }
CMS_CSR_CHUNK(4)
CMS_CSR_CHUNK(8)
CMS_CSR_CHUNK(16)

static void CsrChunk(PetscInt W, PetscInt m, const PetscInt ia[], const PetscInt ja[], const PetscScalar aa[], const PetscScalar *x, PetscScalar *y, PetscBool add)
{
  if (W == 4) CsrChunk4(m, ia, ja, aa, x, y, add);
  else if (W == 8) CsrChunk8(m, ia, ja, aa, x, y, add);
  else CsrChunk16(m, ia, ja, aa, x, y, add);
}

PetscErrorCode CmsMatMatMult(Mat A, Mat X, MatReuse scall, Mat *Y)
{
  Mat                Ad = A, Ao = NULL;
  const PetscInt    *garray = NULL, *ia, *ja, *ib = NULL, *jb = NULL;
  const PetscScalar *aa, *ab = NULL, *x;
  PetscScalar       *y, *xr, *xg = NULL, *yr;
  PetscInt           m, n, N, nc, ldx, ldy, nrow, nnz;
  PetscBool          mpi, done;
  SpmmCtx           *ctx = NULL;
  MPI_Datatype       unit[3];

  PetscFunctionBeginUser;
  if (!CMS_EVENT_SPMM) PetscCall(PetscLogEventRegister("CmsSpmm", MAT_CLASSID, &CMS_EVENT_SPMM));
  PetscCall(PetscObjectTypeCompare((PetscObject)A, MATMPIAIJ, &mpi));
  if (!mpi) {
    PetscBool seq;
    PetscCall(PetscObjectTypeCompare((PetscObject)A, MATSEQAIJ, &seq));
    if (!seq) { /* not an AIJ matrix: PETSc's product */
      PetscCall(MatMatMult(A, X, scall, PETSC_DEFAULT, Y));
      PetscFunctionReturn(0);
    }
  }
  PetscCall(PetscLogEventBegin(CMS_EVENT_SPMM, A, X, 0, 0));
  PetscCall(MatGetLocalSize(A, &m, &n));
  PetscCall(MatGetSize(X, &N, &nc));
  if (scall == MAT_INITIAL_MATRIX) PetscCall(MatCreateDense(PetscObjectComm((PetscObject)A), m, PETSC_DECIDE, PETSC_DETERMINE, nc, NULL, Y));
  if (mpi) {
    PetscCall(MatMPIAIJGetSeqAIJ(A, &Ad, &Ao, &garray));
    PetscCall(SpmmGetCtx(A, Ao, garray, &ctx));
    PetscCall(MatGetRowIJ(Ao, 0, PETSC_FALSE, PETSC_FALSE, &nrow, &ib, &jb, &done));
    PetscCheck(done, PETSC_COMM_SELF, PETSC_ERR_SUP, "no CSR access to the off-diagonal block");
    PetscCall(MatSeqAIJGetArrayRead(Ao, &ab));
    for (PetscInt k = 0; k < 3; k++) { /* rows of 4, 8, 16 values */
      PetscCallMPI(MPI_Type_contiguous(4 << k, MPIU_SCALAR, &unit[k]));
      PetscCallMPI(MPI_Type_commit(&unit[k]));
    }
  }
  PetscCall(MatGetRowIJ(Ad, 0, PETSC_FALSE, PETSC_FALSE, &nrow, &ia, &ja, &done));
  PetscCheck(done, PETSC_COMM_SELF, PETSC_ERR_SUP, "no CSR access to the diagonal block");
  PetscCall(MatSeqAIJGetArrayRead(Ad, &aa));
  nnz = ia[m] + (ctx ? ib[m] : 0);
  PetscCall(PetscMalloc3(PetscMax(n, 1) * CMS_SPMM_CHUNK, &xr, PetscMax(m, 1) * CMS_SPMM_CHUNK, &yr, ctx ? PetscMax(ctx->nghost, 1) * CMS_SPMM_CHUNK : 1, &xg));
  PetscCall(MatDenseGetLDA(X, &ldx));
  PetscCall(MatDenseGetLDA(*Y, &ldy));
  PetscCall(MatDenseGetArrayRead(X, &x));
  PetscCall(MatDenseGetArrayWrite(*Y, &y));
  for (PetscInt c0 = 0; c0 < nc;) {
    PetscInt w = PetscMin(CMS_SPMM_CHUNK, nc - c0), W = w <= 4 ? 4 : (w <= 8 ? 8 : 16);
    for (PetscInt i = 0; i < n; i++) {
      for (PetscInt c = 0; c < w; c++) xr[i * W + c] = x[i + (c0 + c) * ldx];
      for (PetscInt c = w; c < W; c++) xr[i * W + c] = 0;
    }
    if (ctx) PetscCall(PetscSFBcastBegin(ctx->sf, unit[W / 8], xr, xg, MPI_REPLACE));
    CsrChunk(W, m, ia, ja, aa, xr, yr, PETSC_FALSE);
    if (ctx) {
      PetscCall(PetscSFBcastEnd(ctx->sf, unit[W / 8], xr, xg, MPI_REPLACE));
      CsrChunk(W, m, ib, jb, ab, xg, yr, PETSC_TRUE);
    }
    for (PetscInt i = 0; i < m; i++) /* row by row: yr is read once, in order (column by column
                                         strides it by W and costs 3x the time) */
      for (PetscInt c = 0; c < w; c++) y[i + (c0 + c) * ldy] = yr[i * W + c];
    c0 += w;
  }
  PetscCall(MatDenseRestoreArrayWrite(*Y, &y));
  PetscCall(MatDenseRestoreArrayRead(X, &x));
  PetscCall(PetscFree3(xr, yr, xg));
  PetscCall(MatSeqAIJRestoreArrayRead(Ad, &aa));
  PetscCall(MatRestoreRowIJ(Ad, 0, PETSC_FALSE, PETSC_FALSE, &nrow, &ia, &ja, &done));
  if (ctx) {
    PetscCall(MatSeqAIJRestoreArrayRead(Ao, &ab));
    PetscCall(MatRestoreRowIJ(Ao, 0, PETSC_FALSE, PETSC_FALSE, &nrow, &ib, &jb, &done));
    for (PetscInt k = 0; k < 3; k++) PetscCallMPI(MPI_Type_free(&unit[k]));
  }
  PetscCall(MatAssemblyBegin(*Y, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(*Y, MAT_FINAL_ASSEMBLY));
  PetscCall(PetscLogEventEnd(CMS_EVENT_SPMM, A, X, 0, 0));
  PetscCall(PetscLogFlops(2.0 * nc * nnz));
  PetscFunctionReturn(0);
}

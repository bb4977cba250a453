/* Parallel assembly of the stiffness K and consistent mass M on the free DOFs, with exact
   preallocation from the element patterns (MATPREALLOCATOR). */
#include "flexcms.h"

static PetscLogEvent CMS_EVENT_ELEMENT = 0;

static PetscErrorCode CreateOperator(CmsModel model, Mat P, const char name[], Mat *A)
{
  PetscFunctionBeginUser;
  PetscCall(MatCreate(model->comm, A));
  PetscCall(MatSetSizes(*A, model->neq, model->neq, model->neq_global, model->neq_global));
  PetscCall(MatSetType(*A, MATAIJ));
  PetscCall(MatPreallocatorPreallocate(P, PETSC_TRUE, *A));
  PetscCall(MatSetOption(*A, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE));
  PetscCall(PetscObjectSetName((PetscObject)*A, name));
  PetscFunctionReturn(0);
}

PetscErrorCode CmsModelAssemble(CmsModel model, CmsTimer *timer)
{
  Mat       P;
  PetscReal Ke[CMS_ELEM_MAX_DOFS * CMS_ELEM_MAX_DOFS], Me[CMS_ELEM_MAX_DOFS * CMS_ELEM_MAX_DOFS];
  PetscReal mass = 0;
  PetscInt  nc   = model->ncomp;

  PetscFunctionBeginUser;
  if (!CMS_EVENT_ELEMENT) PetscCall(PetscLogEventRegister("CmsElemMatrices", MAT_CLASSID, &CMS_EVENT_ELEMENT));
  PetscCall(CmsStagePush(timer, CMS_STAGE_ASSEMBLE));
  PetscCall(MatDestroy(&model->K));
  PetscCall(MatDestroy(&model->M));
  /* exact nonzero pattern: insert every element's dof pattern once */
  PetscCall(MatCreate(model->comm, &P));
  PetscCall(MatSetSizes(P, model->neq, model->neq, model->neq_global, model->neq_global));
  PetscCall(MatSetType(P, MATPREALLOCATOR));
  PetscCall(MatSetUp(P));
  PetscCall(PetscArrayzero(Ke, CMS_ELEM_MAX_DOFS * CMS_ELEM_MAX_DOFS));
  for (PetscInt e = 0; e < model->nelems; e++) {
    PetscInt        nd  = nc * (model->elem_ptr[e + 1] - model->elem_ptr[e]);
    const PetscInt *eqs = &model->elem_eq[nc * model->elem_ptr[e]];
    PetscCall(MatSetValues(P, nd, eqs, nd, eqs, Ke, INSERT_VALUES));
  }
  PetscCall(MatAssemblyBegin(P, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(P, MAT_FINAL_ASSEMBLY));
  PetscCall(CreateOperator(model, P, "K", &model->K));
  PetscCall(MatDuplicate(model->K, MAT_DO_NOT_COPY_VALUES, &model->M));
  PetscCall(MatSetOption(model->M, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE));
  PetscCall(PetscObjectSetName((PetscObject)model->M, "M"));
  PetscCall(MatDestroy(&P));

  /* An element failure (inverted element) is recorded and made collective before the
     assembly so that no rank waits forever in MatAssemblyBegin. */
  PetscErrorCode fail = 0, fail_all;
  PetscInt       fail_elem = -1;
  for (PetscInt e = 0; e < model->nelems && !fail; e++) {
    PetscInt        nen = model->elem_ptr[e + 1] - model->elem_ptr[e], nd = nc * nen;
    const PetscInt *eqs = &model->elem_eq[nc * model->elem_ptr[e]];
    PetscReal       vol;

    PetscCall(PetscLogEventBegin(CMS_EVENT_ELEMENT, 0, 0, 0, 0));
    fail = CmsElemSolidMatrices(model->elem_type[e], &model->elem_coords[3 * model->elem_ptr[e]], &model->mat[model->elem_mat[e]], Ke, Me, &vol);
    PetscCall(PetscLogEventEnd(CMS_EVENT_ELEMENT, 0, 0, 0, 0));
    if (fail) {
      fail_elem = e;
      break;
    }
    mass += model->mat[model->elem_mat[e]].rho * vol;
    PetscCall(MatSetValues(model->K, nd, eqs, nd, eqs, Ke, ADD_VALUES));
    PetscCall(MatSetValues(model->M, nd, eqs, nd, eqs, Me, ADD_VALUES));
  }
  PetscCallMPI(MPI_Allreduce(&fail, &fail_all, 1, MPI_INT, MPI_MAX, model->comm));
  if (fail_all) {
    if (fail_elem >= 0) PetscCall(PetscFPrintf(PETSC_COMM_SELF, PETSC_STDERR, "flexcms: element %" PetscInt_FMT " (%s) of mesh %s is inverted or degenerate\n", model->elem_id[fail_elem], CmsElemTypeNames[model->elem_type[fail_elem]], model->mesh_path));
    SETERRQ(model->comm, fail_all, "assembly failed: bad element in mesh %s (see above)", model->mesh_path);
  }
  PetscCall(MatAssemblyBegin(model->K, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyBegin(model->M, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(model->K, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(model->M, MAT_FINAL_ASSEMBLY));
  PetscCall(MatSetOption(model->K, MAT_SYMMETRIC, PETSC_TRUE));
  PetscCall(MatSetOption(model->M, MAT_SYMMETRIC, PETSC_TRUE));
  PetscCall(MatSetOption(model->K, MAT_SYMMETRY_ETERNAL, PETSC_TRUE));
  PetscCall(MatSetOption(model->M, MAT_SYMMETRY_ETERNAL, PETSC_TRUE));
  PetscCallMPI(MPI_Allreduce(&mass, &model->mass_total, 1, MPIU_REAL, MPIU_SUM, model->comm));
  PetscCall(CmsStagePop(timer));
  PetscFunctionReturn(0);
}

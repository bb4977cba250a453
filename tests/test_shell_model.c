/* Shell groups declared through the model API (CmsModelAddShellGroup, as a deck reader does),
   without -shells: on the free hyperbolic paraboloid z = 0.3 x y of meshes/hypar_shell.msh
   (8 x 16 warped quads and triangles, group "shell"):
   - a non-positive thickness is an input error; a second declaration of the group replaces the
     first;
   - every node has 6 DOF, the element counts are the mesh's (128 quad4), the group's thickness
     is the last one declared;
   - the assembled mass is rho t times the area of the surface (midpoint rule here), within the
     flat-facet error;
   - K annihilates the six geometric rigid-body motions (translations and rotations, the
     rotations of the nodes included) to round-off, on any number of ranks. */
#include "flexcms.h"
#include "cms_check.h"

static const PetscReal t_shell = 0.01, rho = 7850.0, hypar_c = 0.3;

/* Area of z = c x y over the unit square by the midpoint rule. */
static PetscReal HyparArea(void)
{
  const PetscInt n = 400;
  PetscReal      s = 0;

  for (PetscInt i = 0; i < n; i++)
    for (PetscInt j = 0; j < n; j++) {
      PetscReal x = (i + 0.5) / n, y = (j + 0.5) / n;
      s += PetscSqrtReal(1 + PetscSqr(hypar_c * y) + PetscSqr(hypar_c * x));
    }
  return s / (n * n);
}

static PetscErrorCode TestDeclarations(void)
{
  CmsModel        model;
  PetscErrorCode  ierr;

  PetscFunctionBeginUser;
  PetscCall(CmsModelCreate(PETSC_COMM_WORLD, &model));
  PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
  ierr = CmsModelAddShellGroup(model, "shell", 0.0);
  CHECK(ierr == PETSC_ERR_USER_INPUT, "zero thickness: error %d, expected PETSC_ERR_USER_INPUT", (int)ierr);
  ierr = CmsModelAddShellGroup(model, "shell", -1e-3);
  CHECK(ierr == PETSC_ERR_USER_INPUT, "negative thickness: error %d", (int)ierr);
  PetscCall(PetscPopErrorHandler());
  PetscCall(CmsModelDestroy(&model));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  CmsModel         model;
  CmsModelNodes    nodes;
  CmsModelElements el;
  CmsModelParts    parts;
  CmsModelInfo     info;
  Mat              K, M, R, KR;
  PetscReal        nK, nR, nKR, area;
  PetscInt         n6 = 0, nn;

  PetscCall(SlepcInitialize(&argc, &argv, NULL, NULL));
  PetscCall(TestDeclarations());
  PetscCall(CmsModelCreate(PETSC_COMM_WORLD, &model));
  PetscCall(CmsModelSetFromOptions(model));
  PetscCall(CmsModelAddShellGroup(model, "shell", 2 * t_shell));
  PetscCall(CmsModelAddShellGroup(model, "shell", t_shell)); /* replaces the first */
  PetscCall(CmsModelSetUp(model));
  PetscCall(CmsModelAssemble(model));

  PetscCall(CmsModelGetNodes(model, &nodes));
  PetscCall(CmsModelGetElements(model, &el));
  PetscCall(CmsModelGetParts(model, &parts));
  PetscCall(CmsModelGetInfo(model, &info));
  for (PetscInt a = 0; a < nodes.n; a++) n6 += nodes.ncomp[a] == 6;
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &n6, 1, MPIU_INT, MPI_SUM, PETSC_COMM_WORLD));
  nn = nodes.nglobal;
  CHECK(n6 == nn, "%" PetscInt_FMT " of %" PetscInt_FMT " nodes have 6 DOF", n6, nn);
  CHECK(el.type_count[CMS_ELEM_QUAD4] == 128 && el.type_count[CMS_ELEM_TRI3] > 0, "elements: %" PetscInt_FMT " quad4, %" PetscInt_FMT " tri3", el.type_count[CMS_ELEM_QUAD4], el.type_count[CMS_ELEM_TRI3]);
  CHECK(el.nshells_global == el.type_count[CMS_ELEM_QUAD4] + el.type_count[CMS_ELEM_TRI3], "nshells_global %" PetscInt_FMT, el.nshells_global);
  CHECK(parts.nshell == 1 && parts.shell[0].sec.t == t_shell, "shell groups: %" PetscInt_FMT ", thickness %g", parts.nshell, parts.nshell ? (double)parts.shell[0].sec.t : 0.0);
  area = HyparArea();
  CHECK(PetscAbsReal(info.mass_total - rho * t_shell * area) < 2e-3 * rho * t_shell * area, "mass %.10g, rho t A = %.10g", (double)info.mass_total, (double)(rho * t_shell * area));

  PetscCall(CmsModelGetOperators(model, &K, &M));
  PetscCall(CmsModelGetRigidBodyModes(model, &R));
  PetscCall(MatMatMult(K, R, MAT_INITIAL_MATRIX, PETSC_DEFAULT, &KR));
  PetscCall(MatNorm(K, NORM_INFINITY, &nK));
  PetscCall(MatNorm(R, NORM_INFINITY, &nR));
  PetscCall(MatNorm(KR, NORM_INFINITY, &nKR));
  CHECK(nKR <= 1e-11 * nK * nR, "|K R| = %g, |K| |R| = %g", (double)nKR, (double)(nK * nR));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "shell model API: %" PetscInt_FMT " nodes, mass %.10g (rho t A %.10g), |K R| / (|K| |R|) = %.3e\n", nn, (double)info.mass_total, (double)(rho * t_shell * area), (double)(nKR / (nK * nR))));
  PetscCall(MatDestroy(&KR));
  PetscCall(MatDestroy(&R));
  PetscCall(CmsModelDestroy(&model));
  {
    int fails = nfail;
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &fails, 1, MPI_INT, MPI_SUM, PETSC_COMM_WORLD));
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%s\n", fails ? "FAILED" : "PASSED"));
    PetscCall(SlepcFinalize());
    return fails ? 1 : 0;
  }
}

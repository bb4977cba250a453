/* CmsMeshPartition on the meshes of meshes/ (first and second order, tet and hex, mixed) for 2,
   3 and 4 parts: every element and node in a part and every part used; second-order meshes are
   partitioned on their vertices and each mid-side node must be in the part of the first element
   holding it (the documented rule, checked exactly); the node counts balance (max / mean below
   1.25; the vertices are weighted by the mid-side nodes that follow them) and, on meshes of 300
   elements or more, the partition is local: at most half of the elements cut (nodes in more than
   one part; a partition by node index modulo the parts cuts nearly all). */
#include "flexcms.h"

static PetscErrorCode CheckMesh(const char dir[], const char name[], PetscInt *nfail)
{
  char     path[PETSC_MAX_PATH_LEN];
  CmsMesh  mesh;
  PetscInt ne, nn;

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/%s", dir, name));
  PetscCall(CmsMeshLoadGmsh(path, &mesh));
  ne = mesh.nelems;
  nn = mesh.nnodes;
  for (PetscMPIInt np = 2; np <= 4; np++) {
    PetscMPIInt *epart, *npart;
    PetscInt    *count, *first, cut = 0, cut_modulo = 0, bad_range = 0, bad_rule = 0, empty = 0, nmax = 0;
    PetscBool   *vertex;
    PetscReal    imbalance;

    PetscCall(PetscMalloc5(ne, &epart, nn, &npart, np, &count, nn, &first, nn, &vertex));
    PetscCall(CmsMeshPartition(ne, mesh.elem_ptr, mesh.elem_nodes, nn, np, epart, npart));
    for (PetscInt n = 0; n < nn; n++) {
      first[n]  = -1;
      vertex[n] = PETSC_FALSE;
    }
    for (PetscInt e = 0; e < ne; e++) {
      PetscInt k0 = mesh.elem_ptr[e], len = mesh.elem_ptr[e + 1] - k0, nv = len == 10 ? 4 : (len == 20 ? 8 : len);
      for (PetscInt k = 0; k < len; k++) {
        PetscInt n = mesh.elem_nodes[k0 + k];
        if (first[n] < 0) first[n] = e;
        if (k < nv) vertex[n] = PETSC_TRUE;
      }
      if (epart[e] < 0 || epart[e] >= np) bad_range++;
    }
    for (PetscMPIInt p = 0; p < np; p++) count[p] = 0;
    for (PetscInt n = 0; n < nn; n++) {
      if (npart[n] < 0 || npart[n] >= np) {
        bad_range++;
        continue;
      }
      count[npart[n]]++;
      if (!vertex[n] && first[n] >= 0 && npart[n] != epart[first[n]]) bad_rule++;
    }
    for (PetscMPIInt p = 0; p < np; p++) {
      if (!count[p]) empty++;
      nmax = PetscMax(nmax, count[p]);
    }
    imbalance = (PetscReal)nmax * np / nn;
    for (PetscInt e = 0; e < ne; e++) {
      PetscInt k0 = mesh.elem_ptr[e], k1 = mesh.elem_ptr[e + 1];
      PetscBool c = PETSC_FALSE, cm = PETSC_FALSE;
      for (PetscInt k = k0 + 1; k < k1; k++) {
        if (npart[mesh.elem_nodes[k]] != npart[mesh.elem_nodes[k0]]) c = PETSC_TRUE;
        if (mesh.elem_nodes[k] % np != mesh.elem_nodes[k0] % np) cm = PETSC_TRUE;
      }
      cut += c;
      cut_modulo += cm;
    }
    PetscCall(PetscPrintf(PETSC_COMM_SELF, "%-22s %d parts: nodes max/mean %.3f, cut elements %" PetscInt_FMT " of %" PetscInt_FMT " (by index modulo: %" PetscInt_FMT "), mid-side nodes off their first element's part %" PetscInt_FMT "\n", name, (int)np, (double)imbalance, cut, ne, cut_modulo, bad_rule));
    if (bad_range || empty || bad_rule || !(imbalance < 1.25) || (ne >= 300 && !(2 * cut <= ne))) {
      PetscCall(PetscPrintf(PETSC_COMM_SELF, "FAIL: %s, %d parts: %" PetscInt_FMT " parts out of range, %" PetscInt_FMT " empty parts, %" PetscInt_FMT " mid-side nodes off the rule, imbalance %.3f, cut %" PetscInt_FMT " vs %" PetscInt_FMT "\n", name, (int)np, bad_range, empty, bad_rule, (double)imbalance, cut, cut_modulo));
      (*nfail)++;
    }
    PetscCall(PetscFree5(epart, npart, count, first, vertex));
  }
  PetscCall(CmsMeshDestroy(&mesh));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  const char *dir, *meshes[] = {"bar_tet10.msh", "cube_tet10.msh", "cylinder_tet10.msh", "cube_hex20.msh", "plate100_hex20.msh", "tet4_small.msh", "mixed_small.msh"};
  PetscInt    nfail = 0;

  PetscCall(PetscInitialize(&argc, &argv, NULL, "Tests of the mesh partition"));
  dir = getenv("FLEXCMS_MESHES");
  PetscCheck(dir, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "set FLEXCMS_MESHES to the meshes directory");
  for (size_t i = 0; i < sizeof(meshes) / sizeof(meshes[0]); i++) PetscCall(CheckMesh(dir, meshes[i], &nfail));
  PetscCall(PetscPrintf(PETSC_COMM_SELF, nfail ? "test_partition: %" PetscInt_FMT " failure(s)\n" : "test_partition: all passed\n", nfail));
  PetscCall(PetscFinalize());
  return nfail ? 1 : 0;
}

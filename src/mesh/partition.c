/* Partitioning of the solid mesh with METIS (called directly, on the rank that holds the mesh). */
#include <metis.h>
#include "flexcms.h"

/* epart[e]: rank of element e; npart[n]: rank that owns node n. Nodal-graph partition
   (METIS_PartMeshNodal) so that both element and node partitions balance; deterministic
   (fixed seed) so that a run is reproducible. */
PetscErrorCode CmsMeshPartition(const CmsMesh *mesh, PetscMPIInt nparts, PetscMPIInt *epart, PetscMPIInt *npart)
{
  idx_t  ne = (idx_t)mesh->nelems, nn = (idx_t)mesh->nnodes, np = (idx_t)nparts, objval;
  idx_t *eptr, *eind, *ep, *npt;
  idx_t  options[METIS_NOPTIONS];
  int    status;

  PetscFunctionBeginUser;
  if (nparts == 1) {
    for (PetscInt e = 0; e < mesh->nelems; e++) epart[e] = 0;
    for (PetscInt n = 0; n < mesh->nnodes; n++) npart[n] = 0;
    PetscFunctionReturn(0);
  }
  PetscCheck(mesh->nelems >= nparts, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "mesh has %" PetscInt_FMT " solid elements, fewer than the %d ranks", mesh->nelems, (int)nparts);
  PetscCall(PetscMalloc4(ne + 1, &eptr, mesh->elem_ptr[ne], &eind, ne, &ep, nn, &npt));
  for (PetscInt e = 0; e <= mesh->nelems; e++) eptr[e] = (idx_t)mesh->elem_ptr[e];
  for (PetscInt k = 0; k < mesh->elem_ptr[ne]; k++) eind[k] = (idx_t)mesh->elem_nodes[k];
  METIS_SetDefaultOptions(options);
  options[METIS_OPTION_SEED]    = 12345;
  options[METIS_OPTION_NUMBERING] = 0;
  status = METIS_PartMeshNodal(&ne, &nn, eptr, eind, NULL, NULL, &np, NULL, options, &objval, ep, npt);
  PetscCheck(status == METIS_OK, PETSC_COMM_SELF, PETSC_ERR_LIB, "METIS_PartMeshNodal failed (status %d)", status);
  for (PetscInt e = 0; e < mesh->nelems; e++) epart[e] = (PetscMPIInt)ep[e];
  for (PetscInt n = 0; n < mesh->nnodes; n++) npart[n] = (PetscMPIInt)npt[n];
  PetscCall(PetscFree4(eptr, eind, ep, npt));
  PetscFunctionReturn(0);
}

/* Partitioning of the model with METIS (called directly, on the rank that holds the mesh). */
#include <metis.h>
#include "flexcms.h"

/* Elements e = 0..ne-1 with nodes eind[eptr[e] .. eptr[e+1]) of nn nodes. epart[e]: rank of
   element e; npart[n]: rank that owns node n. Nodal-graph partition (METIS_PartMeshNodal) so
   that both element and node partitions balance; deterministic (fixed seed). */
PetscErrorCode CmsMeshPartition(PetscInt ne, const PetscInt eptr_in[], const PetscInt eind_in[], PetscInt nn, PetscMPIInt nparts, PetscMPIInt *epart, PetscMPIInt *npart)
{
  idx_t  mne = (idx_t)ne, mnn = (idx_t)nn, np = (idx_t)nparts, objval;
  idx_t *eptr, *eind, *ep, *npt;
  idx_t  options[METIS_NOPTIONS];
  int    status;

  PetscFunctionBeginUser;
  if (nparts == 1) {
    for (PetscInt e = 0; e < ne; e++) epart[e] = 0;
    for (PetscInt n = 0; n < nn; n++) npart[n] = 0;
    PetscFunctionReturn(0);
  }
  PetscCheck(ne >= nparts, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "mesh has %" PetscInt_FMT " elements, fewer than the %d ranks", ne, (int)nparts);
  PetscCall(PetscMalloc4(ne + 1, &eptr, eptr_in[ne], &eind, ne, &ep, nn, &npt));
  for (PetscInt e = 0; e <= ne; e++) eptr[e] = (idx_t)eptr_in[e];
  for (PetscInt k = 0; k < eptr_in[ne]; k++) eind[k] = (idx_t)eind_in[k];
  METIS_SetDefaultOptions(options);
  options[METIS_OPTION_SEED]      = 12345;
  options[METIS_OPTION_NUMBERING] = 0;
  status                          = METIS_PartMeshNodal(&mne, &mnn, eptr, eind, NULL, NULL, &np, NULL, options, &objval, ep, npt);
  PetscCheck(status == METIS_OK, PETSC_COMM_SELF, PETSC_ERR_LIB, "METIS_PartMeshNodal failed (status %d)", status);
  for (PetscInt e = 0; e < ne; e++) epart[e] = (PetscMPIInt)ep[e];
  for (PetscInt n = 0; n < nn; n++) npart[n] = (PetscMPIInt)npt[n];
  PetscCall(PetscFree4(eptr, eind, ep, npt));
  PetscFunctionReturn(0);
}

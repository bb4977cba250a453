#pragma once
/* The body of CmsBody, for the body layer's own files (src/body/). */
#include "cms_body.h"

/* The model as the body layer reads it (views, valid while the model lives). */
typedef struct {
  CmsModel          model;
  MPI_Comm          comm;
  CmsModelNodes     nodes;
  CmsModelEquations eqs;
  CmsModelElements  el;
  CmsModelParts     parts;
  CmsModelInfo      info;
  Mat               K, M;
} CmsBodyModel;

typedef struct {
  PetscBool want[10]; /* want[1..9]: -invariants */
  PetscBool extra[10]; /* required by an export */
  PetscBool lumped;
  char      selection[256];
  PetscBool selection_set; /* -invariants given */
} CmsBodyInvariantOptions;

typedef struct {
  PetscBool stress, strain, enabled_only, single;
  PetscInt  ncomp, comp[6]; /* -output_stress_components: the tensor components written, in this order */
} CmsBodyStressOptions;

struct _p_CmsBody {
  MPI_Comm comm;
  /* options */
  char                    groups[1024]; /* -output_nodes */
  PetscBool               topology;     /* connectivity wanted (XDMF) */
  CmsBodyInvariantOptions inv_opts;
  /* results */
  PetscBool         nodes_done;
  CmsBodyNodes      nodes;     /* the arrays below are its */
  PetscInt         *keep, *dof_keep, *topo[CMS_TOPO_NTYPES];
  CmsBodyInvariants inv;
  CmsBodyStressOptions st_opts;
  CmsBodyStresses      st;
  PetscInt            *st_modes, *st_nelem;
  PetscReal           *st_sigma, *st_eps, *st_vm, *st_beam, *st_shell;
  PetscInt            *st_nshell;
  PetscInt            *st_beam_elem, *st_beam_node, *st_beam_end;
  PetscReal        *I3, *I4, *I5, *I6, *I8, *I9;
};

PetscErrorCode CmsBodyModelGet(CmsModel model, CmsBodyModel *bm);
PetscErrorCode CmsBodyInvariantsSetFromOptions(CmsBody body);
PetscErrorCode CmsBodyInvariantsReset(CmsBody body);
PetscErrorCode CmsBodyNodesReset(CmsBody body);
PetscErrorCode CmsBodyCheckModel(CmsBody body, CmsModel model);
PetscErrorCode CmsBodyStressSetFromOptions(CmsBody body);
PetscErrorCode CmsBodyStressCheckModel(CmsBody body, CmsModel model);
PetscErrorCode CmsBodyStressReset(CmsBody body);

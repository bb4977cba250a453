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

/* The boundary DOF in the order of the constraint-mode columns (the equation order), replicated. */
typedef struct {
  PetscInt   nb;
  PetscInt  *node_id, *comp, *attach; /* [nb] */
  PetscReal *x;                       /* [nb][3] node position */
  PetscReal *Phib;                    /* [nb][nf] rows of the final modes, row-major */
  PetscReal  ref[3];                  /* centroid of the interface nodes */
} CmsBodyBoundary;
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
  /* effective mass and interface compliance (effmass.c, flexibility.c) */
  PetscReal            mass_warn, flex_warn; /* -cms_mass_fraction_warn, -cms_flexibility_warn */
  CmsBodyEffectiveMass em;
  PetscReal           *q_freq, *q_L, *q_eff, *f_L, *f_eff;
  CmsBodyFlexibility   fl;
  PetscInt            *fl_node, *fl_comp, *fl_attach;
  CmsEquilibration    *fl_equil;
  PetscReal           *fl_all, *fl_en, *fl_frac;
};

PetscErrorCode CmsBodyModelGet(CmsModel model, CmsBodyModel *bm);
PetscErrorCode CmsBodyInvariantsSetFromOptions(CmsBody body);
PetscErrorCode CmsBodyInvariantsReset(CmsBody body);
PetscErrorCode CmsBodyNodesReset(CmsBody body);
PetscErrorCode CmsBodyCheckModel(CmsBody body, CmsModel model);
PetscErrorCode CmsBodyParticipationSetFromOptions(CmsBody body);
PetscErrorCode CmsBodyParticipationReset(CmsBody body);
/* The boundary DOF, their rigid motions R_b (nb x 6 row-major, about b->ref) and Phi's rows. */
PetscErrorCode CmsBodyBoundaryGet(const CmsBodyModel *bm, const CmsReductionModes *modes, CmsBodyBoundary *b);
PetscErrorCode CmsBodyBoundaryRigid(const CmsBodyBoundary *b, const PetscReal p[3], PetscReal Rb[]);
PetscErrorCode CmsBodyBoundaryDestroy(CmsBodyBoundary *b);
PetscErrorCode CmsBodyComputeFlexibility(CmsBody body, const CmsBodyModel *bm, const CmsReductionModes *modes, const CmsBodyBoundary *b);
PetscErrorCode CmsBodyStressSetFromOptions(CmsBody body);
PetscErrorCode CmsBodyStressCheckModel(CmsBody body, CmsModel model);
PetscErrorCode CmsBodyStressReset(CmsBody body);

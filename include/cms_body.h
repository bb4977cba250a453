#pragma once
/* The body layer: results of the flexible body beyond the reduction, computed from the model and
   the final modes: the node subset written (-output_nodes) with the element connectivity of the
   XDMF sidecar, and the inertia invariants I1..I9 of the floating frame of reference formulation
   (Adams FLEX_BODY, Exudyn, MBDyn). The writers of the output layer only format them.

   CmsBody is opaque (include/flexcms/private/bodyimpl.h); its options: -output_nodes,
   -invariants, -invariants_mass, -output_stress, -output_strain, -output_stress_modes,
   -output_stress_precision. */
#include "cms_assembly.h"
#include "cms_reduce.h"

typedef struct _p_CmsBody *CmsBody;

/* XDMF element types of the /mesh/topology datasets (beams as Polyline, kept nodes as Polyvertex). */
typedef enum { CMS_TOPO_TET4, CMS_TOPO_TET10, CMS_TOPO_HEX8, CMS_TOPO_HEX20, CMS_TOPO_WEDGE6, CMS_TOPO_BEAM2, CMS_TOPO_TRI3, CMS_TOPO_QUAD4, CMS_TOPO_VERTEX, CMS_TOPO_NTYPES } CmsTopoType;
extern const char *const CmsTopoNames[]; /* dataset names: tet4, tet10, ..., beam2, vertex */
extern const char *const CmsTopoXdmf[];  /* XDMF TopologyType */
extern const PetscInt    CmsTopoNodes[]; /* nodes per element */

/* The nodes written: all, or the -output_nodes subset plus the attachment and boundary nodes. */
typedef struct {
  PetscBool       subset;                         /* -output_nodes given */
  const char     *groups;                         /* -output_nodes as given, "" = all */
  PetscInt        nkeep, keep_start, nkeep_global; /* kept nodes: this rank's block of the kept numbering */
  const PetscInt *keep;                           /* [nkeep] local indices of the kept nodes, ascending */
  PetscInt        nkdof, kdof_start, nkdof_global; /* their DOFs (the /dofs rows written) */
  const PetscInt *dof_keep;                       /* [model ndof] row in the written /dofs, -1 if not written */
  PetscBool       topology;                       /* connectivity built (CmsBodySetTopology) */
  PetscInt        ntopo[CMS_TOPO_NTYPES];         /* elements per type (global) */
  PetscInt        tstart[CMS_TOPO_NTYPES], tcount[CMS_TOPO_NTYPES]; /* this rank's block of rows */
  const PetscInt *topo[CMS_TOPO_NTYPES];          /* [tcount][nodes] 0-based indices of the written nodes, XDMF order */
} CmsBodyNodes;

/* The inertia invariants computed (have[1..9]); arrays row-major as written. I5 and I9 (node sums
   of M x M products) are held on rank 0 only (NULL elsewhere). */
typedef struct {
  PetscBool        have[10];
  PetscBool        lumped;      /* mass convention: lumped (Adams) or consistent */
  const char      *selection;   /* -invariants as given */
  char             added[32];   /* invariants added for the exports, e.g. "1,2,7" ("" none) */
  PetscInt         nm;          /* modes */
  PetscReal        I1, I2[3], I7[9];
  const PetscReal *I3, *I4;     /* [3][nm] */
  const PetscReal *I5;          /* [3][nm][nm] (rank 0) */
  const PetscReal *I6;          /* [nm][nm] */
  const PetscReal *I8;          /* [3][3][nm] */
  const PetscReal *I9;          /* [9][nm][nm] (rank 0) */
} CmsBodyInvariants;

/* Modal stresses and strains at the written nodes (-output_stress, -output_strain;
   docs/theory/stresses.md): for every mode written, the node average over the solid elements
   sharing the node of the element values at the node, global axes, components xx yy zz xy yz zx
   (engineering shear strains). Arrays of this rank's written nodes (CmsBodyNodes.keep order). */
typedef struct {
  PetscBool        stress, strain; /* computed */
  PetscBool        single;         /* -output_stress_precision single: written as float32 */
  PetscBool        enabled_only;   /* -output_stress_modes enabled */
  PetscInt         ncomp;          /* -output_stress_components: the tensor components written (the arrays hold all 6) */
  const PetscInt  *comp;           /* [ncomp] their indices in xx yy zz xy yz zx */
  PetscInt         nm;             /* modes with stresses */
  const PetscInt  *modes;          /* [nm] their final mode numbers (0-based rows of /modes) */
  PetscInt         nkeep;          /* this rank's written nodes */
  const PetscReal *sigma, *eps;    /* [nm][nkeep][6], NaN at a node without solid element */
  const PetscReal *vm;             /* [nm][nkeep] von Mises equivalent of sigma (with stress); at a node of
                                      shells only, the larger of the shells' bottom and top values */
  const PetscInt  *nelem;          /* [nkeep] solid elements averaged at the node */
  /* shells (with stress, in a model with shells): bottom (z = -t/2 along the element normal),
     mid-surface and top fibre stresses, global tensors, averaged over the shells at the node */
  PetscBool        shells;
  const PetscReal *shell;          /* [3][nm][nkeep][6] bottom, mid, top; NaN at a node of no shell */
  const PetscInt  *nshell;         /* [nkeep] shell elements averaged at the node */
  /* beams (with stress): the section forces N, Vy, Vz, T, My, Mz (element axes) at every beam end
     whose node is written, one row per (element, end), not averaged */
  PetscInt         nbrows, nbrows_global, brow_start; /* this rank's rows, all rows, its first */
  const PetscReal *beam;           /* [nm][nbrows][6] */
  const PetscInt  *beam_elem, *beam_node, *beam_end; /* [nbrows] element id, node id, end (0, 1) */
} CmsBodyStresses;

extern const char *const CmsStressComponentNames[6]; /* "xx", "yy", "zz", "xy", "yz", "zx" */

PetscErrorCode CmsBodyCreate(MPI_Comm comm, CmsBody *body);
PetscErrorCode CmsBodySetFromOptions(CmsBody body);
/* Invariants an export needs whatever -invariants says (computed and written too). */
PetscErrorCode CmsBodyRequireInvariants(CmsBody body, PetscInt n, const PetscInt which[]);
/* The element connectivity of the written nodes is wanted (the XDMF sidecar). */
PetscErrorCode CmsBodySetTopology(CmsBody body, PetscBool flg);
/* Before CmsModelSetUp: what the body needs of the model's set-up (the -output_nodes groups). */
PetscErrorCode CmsBodySetUpModel(CmsBody body, CmsModel model);
/* The written nodes and their connectivity (collective; after CmsModelSetUp). */
PetscErrorCode CmsBodyComputeNodes(CmsBody body, CmsModel model);
/* The invariants of the final modes (collective; after CmsReductionCompute). */
PetscErrorCode CmsBodyComputeInvariants(CmsBody body, CmsModel model, CmsReduction red);
/* The stresses and strains of the final modes at the written nodes (collective; after
   CmsBodyComputeNodes and CmsReductionCompute; nothing unless asked). */
PetscErrorCode CmsBodyComputeStresses(CmsBody body, CmsModel model, CmsReduction red);
/* What was asked (-output_stress, -output_strain), known after CmsBodySetFromOptions. */
PetscErrorCode CmsBodyGetStressOptions(CmsBody body, PetscBool *stress, PetscBool *strain);
PetscErrorCode CmsBodyGetStresses(CmsBody body, CmsBodyStresses *st);
PetscErrorCode CmsBodyGetNodes(CmsBody body, CmsBodyNodes *nodes);
PetscErrorCode CmsBodyGetInvariants(CmsBody body, CmsBodyInvariants *inv);
PetscErrorCode CmsBodyDestroy(CmsBody *body);

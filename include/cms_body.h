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

/* Modal effective mass (docs/theory/effective-mass.md); the 6 directions x, y, z, rx, ry, rz,
   arrays row-major [mode][6], 6 x 6 matrices row-major. Replicated. */
typedef struct {
  PetscBool        fixed;         /* the fixed-interface table (Craig-Bampton raw basis) computed */
  PetscReal        ref[3];        /* the interface reference point: centroid of the interface nodes */
  PetscInt         nq;            /* fixed-boundary modes (the raw normal modes) */
  const PetscReal *q_freq;        /* [nq] Hz */
  const PetscReal *q_L, *q_eff;   /* [nq][6] participation factors L = Mhat_qb R_b, effective mass L^2/m */
  PetscReal        q_Mrr[36];     /* R_b^T Mhat_bb R_b: rigid mass about ref */
  PetscReal        q_resid[36];   /* q_Mrr - sum_k L_k^T L_k / m_k: carried by the constraint modes */
  PetscBool        final;         /* the final-basis table computed */
  PetscReal        cm[3];         /* centre of mass of the free DOFs' mass */
  PetscInt         nf;
  const PetscReal *f_L, *f_eff;   /* [nf][6] L = Phi^T M R_cm, effective mass L^2/m */
  PetscReal        f_Mrr[36];     /* R_cm^T M R_cm */
  PetscBool        supported;     /* fixed interface (cb) or supports: the fraction is checked */
  PetscReal        warn;          /* -cms_mass_fraction_warn */
  PetscReal        fraction[6];   /* share of the rigid mass the retained modes carry per direction (-1: not defined) */
  char             note[128];     /* why a table is missing ("" none) */
} CmsBodyEffectiveMass;

/* Interface compliance kept by the enabled modes (docs/theory/effective-mass.md): one load
   pattern per boundary DOF; measured only when a non-rigid final mode is disabled. */
typedef enum { CMS_EQUIL_NONE, CMS_EQUIL_REACTIONS, CMS_EQUIL_INERTIA } CmsEquilibration;
extern const char *const CmsEquilibrationNames[];
typedef struct {
  PetscBool               have;
  PetscInt                npat;
  const PetscInt         *node_id, *comp, *attach; /* [npat] node id, component 0..5, spider index or -1 */
  const CmsEquilibration *equil;                   /* [npat] */
  const PetscReal        *c_all, *c_en, *fraction; /* [npat] compliance of all non-rigid / the enabled final modes, ratio */
  PetscReal               warn;                    /* -cms_flexibility_warn */
  PetscReal               min_fraction;
} CmsBodyFlexibility;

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
/* The modal effective mass and, when a non-rigid mode is disabled, the interface compliance the
   enabled modes keep; warnings below -cms_mass_fraction_warn, -cms_flexibility_warn (collective;
   after CmsReductionCompute). */
PetscErrorCode CmsBodyComputeParticipation(CmsBody body, CmsModel model, CmsReduction red);
PetscErrorCode CmsBodyGetEffectiveMass(CmsBody body, CmsBodyEffectiveMass *em);
PetscErrorCode CmsBodyGetFlexibility(CmsBody body, CmsBodyFlexibility *fl);

/* The stresses and strains of the final modes at the written nodes (collective; after
   CmsBodyComputeNodes and CmsReductionCompute; nothing unless asked). */
PetscErrorCode CmsBodyComputeStresses(CmsBody body, CmsModel model, CmsReduction red);
/* What was asked (-output_stress, -output_strain), known after CmsBodySetFromOptions. */
PetscErrorCode CmsBodyGetStressOptions(CmsBody body, PetscBool *stress, PetscBool *strain);
PetscErrorCode CmsBodyGetStresses(CmsBody body, CmsBodyStresses *st);
PetscErrorCode CmsBodyGetNodes(CmsBody body, CmsBodyNodes *nodes);
PetscErrorCode CmsBodyGetInvariants(CmsBody body, CmsBodyInvariants *inv);
PetscErrorCode CmsBodyDestroy(CmsBody *body);

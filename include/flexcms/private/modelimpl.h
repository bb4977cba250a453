#pragma once
/* The body of CmsModel, for the model layer's own files (src/model/). Every other layer reads the
   model through the views of cms_model.h. */
#include "cms_model.h"

typedef struct {
  char     group[CMS_NAME_LEN];
  PetscInt mask; /* bit c set: component c is fixed */
} CmsSupport;

/* One weight group of an RBE3 spider: every node of the mesh group adds w to its weight in the
   translation components of mask (bit c: component c). */
typedef struct {
  PetscInt  spider;
  char      group[CMS_NAME_LEN];
  PetscReal w;
  PetscInt  mask;
} CmsRbe3WeightGroup;

struct _p_CmsModel {
  MPI_Comm comm;
  /* options */
  char            mesh_path[PETSC_MAX_PATH_LEN];
  char            mesh_format[64]; /* -mesh_format, "" = by extension */
  PetscBool       node_order_bfs;  /* -cms_node_order bfs (default) | input */
  PetscBool       allow_free_parts; /* -cms_allow_free_components: a part without support or interface only warns */
  PetscInt        nparts_global;   /* connected parts of the model (elements, spiders) */
  CmsAssemblyType assembly;
  PetscInt        nsupports;
  CmsSupport     *supports;
  PetscInt        ninterfaces;
  char (*interfaces)[CMS_NAME_LEN];
  PetscInt           nspiders;
  CmsSpider         *spiders;
  PetscInt           nrbe3w;  /* weight groups of the RBE3 spiders with CMS_RBE3_GROUPS weights */
  CmsRbe3WeightGroup *rbe3w;
  PetscInt           nbeamgroups;
  CmsBeamGroup      *beamgroups;
  PetscInt           npmgroups;
  CmsPointMassGroup *pmgroups;
  PetscInt           nshellgroups;
  CmsShellGroup     *shellgroups;
  PetscReal          shell_warp_limit; /* -shell_warp_limit: warn about quads warped by more (degrees) */
  PetscBool          shell_mass_lumped; /* -shell_mass lumped: every shell group with the lumped mass */
  char               keep_groups[1024]; /* groups whose nodes are flagged in node_keep (CmsModelSetKeepGroups) */
  char               keep_opt[64];      /* the option that named them, for messages */
  /* materials: one per group of the mesh plus the default (last) */
  PetscInt     nmat;
  CmsMaterial *mat;
  char (*mat_name)[CMS_NAME_LEN];
  /* mesh summary (all ranks) */
  PetscInt  ngroups;
  char (*group_name)[CMS_NAME_LEN];
  PetscInt *group_dim;
  PetscInt  nelems_global;
  PetscInt  elem_type_count[CMS_ELEM_NTYPES];
  /* nodes: global count, this rank's owned block [node_start, node_start + nnodes); spider
     nodes are nodes too. DOFs ("/dofs" order): node-major, node_ncomp[a] components each,
     this rank's block [dof_start, dof_start + ndof) */
  PetscInt   nnodes_global, node_start, nnodes;
  PetscInt   ndof_global, dof_start, ndof;
  PetscInt  *node_ids;    /* [nnodes] mesh node tags (spider nodes: above the largest mesh tag) */
  PetscReal *coords;      /* [nnodes][3] */
  PetscInt  *node_ncomp;  /* [nnodes] 3 (solid) or 6 (beam, spider node) */
  PetscInt  *node_eq;     /* [nnodes][CMS_MAX_COMP] equation, CMS_EQ_FIXED, CMS_EQ_DEPENDENT, or CMS_EQ_NONE */
  PetscInt  *node_spider; /* [nnodes] RBE2 spider the node depends on, -1 */
  PetscInt  *node_attach; /* [nnodes] spider index if the node is a spider's independent node, -1 */
  PetscInt  *node_keep;   /* [nnodes] 1 if the node is in one of keep_groups */
  PetscInt   nbeams_global, npoints_global, nshells_global;
  /* equations: global count, this rank's block [eq_start, eq_start + neq) */
  PetscInt   neq_global, eq_start, neq;
  PetscInt   nfixed_global;
  PetscInt   nlag_global; /* RBE3 Lagrange-multiplier equations (no node, no DOF; last in their rank's block) */
  PetscBool *eq_boundary; /* [neq] the equation is a boundary (interface) DOF */
  PetscInt   nboundary_global;
  /* elements assigned to this rank (self-contained packets) */
  PetscInt     nelems;
  CmsElemType *elem_type;
  PetscInt    *elem_id;   /* mesh element tag */
  PetscInt    *elem_ord;  /* position in the mesh's element order (solids, then lines, then point masses) */
  PetscInt    *elem_mat;  /* solids: index into mat; beams: into beamgroups; points: into pmgroups */
  PetscInt    *elem_ptr;  /* [nelems+1] offsets in nodes; coords at 3*ptr, elem_dep and elem_node at ptr */
  PetscReal   *elem_coords;
  PetscInt    *elem_node; /* per element node: its global index in the model numbering */
  PetscInt    *elem_dep;  /* per element node: RBE2 spider it depends on, -1 */
  PetscInt    *elem_kptr; /* [nelems+1] offsets of the kernel DOF equations (per node 3 or 6) */
  PetscInt    *elem_keq;  /* kernel DOF equations (CMS_EQ_DEPENDENT for dependent nodes) */
  PetscInt    *elem_gptr; /* [nelems+1] offsets of the assembled ("generalized") DOF equations */
  PetscInt    *elem_geq;  /* kernel DOFs of independent nodes, then 6 per spider touched */
  /* assembled operators on the free DOFs (CmsModelSetOperators) */
  Mat       K, M;
  PetscReal mass_total;  /* sum of the element masses (solids, beams) and point masses */
  PetscReal mass_points; /* of which point masses */
  /* a model read from assembled matrices (-matrices; src/model/rawmodel.c), NULL for a mesh */
  struct _CmsRawModel *raw;
  char     *deck_report; /* an input deck's notes and the options it implied (CmsModelDeckSetFromOptions), NULL */
};

/* Internal steps of the set-up (src/model/). */
PetscErrorCode CmsModelAttachmentsSetFromOptions(CmsModel model);
PetscErrorCode CmsModelShellsSetFromOptions(CmsModel model);
PetscErrorCode CmsModelParseSupports(CmsModel model, PetscInt n, char *specs[]);
PetscErrorCode CmsMaterialsSetFromOptions(CmsModel model);
PetscErrorCode CmsMaterialsCheckUsed(CmsModel model, const PetscInt used[]);
PetscErrorCode CmsDofMapCheckGroups(CmsModel model);
/* A model from assembled matrices (src/model/rawmodel.c). */
PetscErrorCode CmsModelRawSetFromOptions(CmsModel model, PetscOptionItems *PetscOptionsObject);
PetscErrorCode CmsModelRawLoadMap(CmsModel model);
PetscErrorCode CmsModelSetUpRaw(CmsModel model);
PetscErrorCode CmsModelRawDestroy(CmsModel model);
PetscErrorCode CmsModelDeckSetFromOptions(CmsModel model, const CmsMeshFormat *fmt);

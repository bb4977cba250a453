#pragma once
/* The model layer: the distributed discretization, from a mesh or from assembled matrices
   (-matrices: src/model/rawmodel.c, nodes from the DOF map, no elements). Rank 0 reads and
   partitions the mesh; every rank owns a contiguous block of nodes and, inside it, a contiguous block of equations (free
   DOFs, then the RBE3 multipliers of the spiders it holds). K and M live on the free DOFs only;
   fixed DOFs are removed, the DOFs of nodes tied to RBE2 spiders eliminated.

   CmsModel is opaque (its body is in include/flexcms/private/modelimpl.h); the layers above read
   it through the views below: plain structs of counts and const pointers into the model, valid
   until the model is destroyed. */
#include "cms_mesh.h"
#include "cms_linalg.h"

#define CMS_MAX_COMP 6 /* ux uy uz rx ry rz */
#define CMS_EQ_FIXED     (-1) /* removed by a support */
#define CMS_EQ_NONE      (-2) /* the node has no such component (rotations of a solid node) */
#define CMS_EQ_DEPENDENT (-3) /* eliminated by an RBE2 spider */

typedef struct _p_CmsModel *CmsModel;

typedef enum {
  CMS_SPIDER_RBE2, /* rigid: dependent nodes follow the independent node rigidly */
  CMS_SPIDER_RBE3  /* interpolation: the node moves with the weighted least-squares rigid fit of its
                      group's nodes (Lagrange multipliers, no added stiffness) */
} CmsSpiderType;

typedef enum {
  CMS_RBE3_UNIFORM, /* every node of the group weighs 1 */
  CMS_RBE3_AREA,    /* tributary area: each solid face in the group shares its area among its nodes */
  CMS_RBE3_GROUPS   /* per node: the sum of the weights of the weight groups it is in (-spider_<group>_weights g1:w1,g2:w2,...) */
} CmsRbe3Weights;

/* An attachment point: a 6-DOF node tied to the nodes of a physical group (replicated). */
typedef struct {
  char          group[CMS_NAME_LEN];
  CmsSpiderType type;
  PetscInt      mesh_node; /* -spider_<group>_node: tag of an existing mesh node used as the independent node, or -1 */
  PetscBool     has_point; /* -spider_<group>_point x,y,z given */
  PetscReal     x[3];      /* position of the independent node */
  PetscInt      node_id;   /* its node id (new nodes get ids above the mesh's largest tag) */
  PetscInt      eq[6];     /* its global equation numbers (-1 fixed) */
  PetscInt      ndep;      /* dependent nodes (RBE2) or nodes of the weighted average (RBE3) */
  /* RBE3: u_s = sum_d C_d u_d with C_d = A^{-1} w_d [I; r_d x] (r_d = x_d - x_s, A = sum_d w_d B_d^T B_d,
     B_d = [I, -r_d x]); enforced by 6 Lagrange multipliers scaled by lag_scale */
  CmsRbe3Weights weights;
  PetscReal     Ainv[36];  /* A^{-1}, row-major */
  PetscReal     wsum;      /* sum of the weights */
  PetscReal     lag_scale; /* the constraint rows are lag_scale (u_s - sum_d C_d u_d) */
  PetscInt      lag_eq;    /* first of its 6 multiplier equations (global), -1 for RBE2 */
} CmsSpider;

/* Beam section and material of one physical group of line elements. */
typedef struct {
  char           group[CMS_NAME_LEN];
  CmsBeamSection sec;
  PetscBool      has_v; /* orientation vector given */
  PetscInt       mat;   /* index into the materials (the group's) */
} CmsBeamGroup;

/* Section and material of one physical group of flat shell elements (tri3, quad4): a
   homogeneous isotropic shell of thickness sec.t (Nastran PSHELL with MID1 = MID2, no offset);
   orthotropic and layered sections are not supported. */
typedef struct {
  char            group[CMS_NAME_LEN];
  CmsShellSection sec;
  PetscInt        mat; /* index into the materials (the group's) */
} CmsShellGroup;

/* Point mass (CONM2-like) of one physical group: on every node of the group. */
typedef struct {
  char      group[CMS_NAME_LEN];
  PetscReal m;          /* mass */
  PetscReal inertia[9]; /* inertia tensor about the mass centre, row-major */
  PetscReal offset[3];  /* mass centre - node (basic axes), rigidly tied to the node; 0: on the node */
} CmsPointMassGroup;

/* How K and M are assembled (-cms_assembly): own CSR pattern and values (default), or
   MATPREALLOCATOR + MatSetValues (an independent cross-check). */
typedef enum {
  CMS_ASSEMBLY_CSR,
  CMS_ASSEMBLY_PETSC
} CmsAssemblyType;
extern const char *const CmsAssemblyTypes[];

/* ---- Views ---- */
/* Nodes of this rank; DOFs in the "/dofs" order: node-major, ncomp[a] components each. */
typedef struct {
  PetscInt         nglobal, start, n; /* nodes: global count, this rank's block [start, start + n) */
  const PetscInt  *id;                /* [n] mesh node ids (spider nodes: above the mesh's largest) */
  const PetscReal *x;                 /* [n][3] coordinates */
  const PetscInt  *ncomp;             /* [n] 3 (solid) or 6 (beam, shell, spider node) */
  const PetscInt  *eq;                /* [n][CMS_MAX_COMP] equation, CMS_EQ_FIXED, CMS_EQ_DEPENDENT or CMS_EQ_NONE */
  const PetscInt  *spider;            /* [n] RBE2 spider the node depends on, -1 */
  const PetscInt  *attach;            /* [n] spider whose independent node this is, -1 */
  PetscInt         ndof_global, dof_start, ndof;
} CmsModelNodes;

/* Equations: the free DOFs, then (last in their rank's block) the RBE3 multipliers. */
typedef struct {
  PetscInt         nglobal, start, n; /* this rank's block [start, start + n) */
  const PetscBool *boundary;          /* [n] a boundary (interface) DOF */
  PetscInt         nboundary_global, nfixed_global, nlag_global;
} CmsModelEquations;

/* Elements of this rank, as self-contained packets. */
typedef struct {
  PetscInt           n;
  const CmsElemType *type;
  const PetscInt    *id;   /* mesh element ids (point masses: the node's id) */
  const PetscInt    *ord;  /* position in the mesh's element order (solids, lines, shells, point masses; -1 for RBE3 rows) */
  const PetscInt    *prop; /* solids: material; beams: beam group; shells: shell group; points: point-mass group; RBE3: spider */
  const PetscInt    *ptr;  /* [n+1] offsets in element nodes: x at 3 ptr[e], dep and node at ptr[e] */
  const PetscReal   *x;    /* node coordinates */
  const PetscInt    *node; /* per element node: the node's global index in the model numbering (-1 for RBE3 rows) */
  const PetscInt    *dep;  /* per element node: RBE2 spider it depends on, -1 */
  const PetscInt    *kptr; /* [n+1] offsets of the kernel DOF equations (per node 3 or 6) */
  const PetscInt    *keq;  /* kernel DOF equations (CMS_EQ_DEPENDENT for dependent nodes) */
  const PetscInt    *gptr; /* [n+1] offsets of the assembled ("generalized") DOF equations */
  const PetscInt    *geq;  /* kernel DOFs of independent nodes, then 6 per spider touched */
  PetscInt           nglobal, type_count[CMS_ELEM_NTYPES]; /* mesh elements of every rank (not RBE3 rows) */
  PetscInt           nbeams_global, npoints_global, nshells_global;
} CmsModelElements;

/* What the elements refer to (replicated). */
typedef struct {
  PetscInt                 nmat;
  const CmsMaterial       *mat;
  const char (*mat_name)[CMS_NAME_LEN];
  PetscInt                 nbeam;
  const CmsBeamGroup      *beam;
  PetscInt                 nshell;
  const CmsShellGroup     *shell;
  PetscInt                 npm;
  const CmsPointMassGroup *pm;
  PetscInt                 nspider;
  const CmsSpider         *spider;
} CmsModelParts;

/* The mesh as a whole (replicated). */
typedef struct {
  const char *mesh_path;
  PetscInt    ngroups;
  const char (*group_name)[CMS_NAME_LEN];
  const PetscInt *group_dim;
  PetscReal   mass_total;  /* sum of the element masses (solids, beams, shells) and point masses (after assembly) */
  PetscReal   mass_points; /* of which point masses */
  PetscInt    nparts;      /* connected parts (elements and spiders join nodes) */
  PetscBool   matrices;    /* the model was read from assembled matrices (-matrices): no elements, groups or materials */
  PetscBool   components;  /* every equation's node and component known (a mesh, or -matrices with a DOF map) */
  PetscBool   coordinates; /* node positions known (a mesh, or -matrices with a DOF map that has x, y, z) */
  const char *deck_report; /* an input deck: its notes and the model options it implied, lines; NULL for a plain mesh */
} CmsModelInfo;

PetscErrorCode CmsModelCreate(MPI_Comm comm, CmsModel *model);
PetscErrorCode CmsModelSetFromOptions(CmsModel model);
/* Declare the physical group `group` of the mesh a group of flat shells (its 3-node triangles
   and 4-node quadrangles, 6 DOF per node) of thickness t, with the PSHELL defaults of
   CmsShellSectionDefault and the group's material (-material_<group>_E ...). Before
   CmsModelSetUp; the same as -shells group -shell_<group>_t t, and replaces an earlier
   declaration of the group. Errors (PETSC_ERR_USER_INPUT, naming the group): t not positive. */
PetscErrorCode CmsModelAddShellGroup(CmsModel model, const char group[], PetscReal t);
/* The same with a full section (bending ratio 12I/t^3, shear ratio); the thickness and the ratios
   are checked as by CmsModelAddShellGroup, and sec->lumped must be false (the model assembles
   the consistent mass of every element). */
PetscErrorCode CmsModelAddShellGroupSection(CmsModel model, const char group[], const CmsShellSection *sec);
/* Read (rank 0), partition (METIS), number DOFs, distribute elements and nodes. */
PetscErrorCode CmsModelSetUp(CmsModel model);
PetscErrorCode CmsModelDestroy(CmsModel *model);
PetscErrorCode CmsModelGetComm(CmsModel model, MPI_Comm *comm);

PetscErrorCode CmsModelGetNodes(CmsModel model, CmsModelNodes *nodes);
PetscErrorCode CmsModelGetEquations(CmsModel model, CmsModelEquations *eqs);
PetscErrorCode CmsModelGetElements(CmsModel model, CmsModelElements *elems);
PetscErrorCode CmsModelGetParts(CmsModel model, CmsModelParts *parts);
PetscErrorCode CmsModelGetInfo(CmsModel model, CmsModelInfo *info);
PetscErrorCode CmsModelGetAssemblyType(CmsModel model, CmsAssemblyType *type);
/* Index of the group named name (-1 if none). */
PetscErrorCode CmsModelFindGroup(CmsModel model, const char name[], PetscInt *g);

/* The assembled operators on the free DOFs (set by CmsModelAssemble), NULL before; the model
   keeps its references. */
PetscErrorCode CmsModelGetOperators(CmsModel model, Mat *K, Mat *M);
PetscErrorCode CmsModelSetOperators(CmsModel model, Mat K, Mat M, PetscReal mass);

/* Kernel DOFs per node of an element type on a node with node_ncomp components. */
PetscInt       CmsElemKernelComp(CmsElemType type, PetscInt node_ncomp);
/* The element transformation of an element touching RBE2 spiders: T (nk x ng, row-major) maps the
   assembled DOFs to the kernel DOFs (u_d = u_s + theta_s x (x_d - x_s), theta_d = theta_s). */
PetscErrorCode CmsModelElementTransform(CmsModel model, PetscInt e, PetscInt nk, PetscInt ng, PetscReal T[]);

/* Boundary equations as an IS (global numbering, this rank's part). */
PetscErrorCode CmsModelGetBoundaryIS(CmsModel model, IS *is_b);
/* Deterministic weights for the eigenvector sign convention: a pseudo-random function of
   (node id, component), so signs do not depend on the number of ranks. */
PetscErrorCode CmsModelGetSignWeights(CmsModel model, Vec *w);
/* Geometric rigid-body motions (3 translations, 3 rotations about the node centroid) on the free
   DOFs: a dense n x 6 matrix; NULL for a model without node positions (-matrices without
   coordinates: the reduction finds the rigid-body modes as the null space of K). */
PetscErrorCode CmsModelGetRigidBodyModes(CmsModel model, Mat *R);
/* Before CmsModelSetUp: flag the nodes of these groups (comma-separated; a group carrying a
   spider means the spider's node) for a layer above (the written node subset); at set-up an
   unknown group is an error naming opt. */
PetscErrorCode CmsModelSetKeepGroups(CmsModel model, const char opt[], const char groups[]);
/* After set-up: per node of this rank 1 if it is in one of those groups, else 0 (NULL when no
   groups were given). */
PetscErrorCode CmsModelGetKeepFlags(CmsModel model, const PetscInt **flag);

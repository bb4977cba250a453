#pragma once
/* Private to the model's set-up (src/model/setup.c, packets.c, distribute.c): the intermediate
   state on the mesh rank and the packets it sends. */
#include "flexcms/private/modelimpl.h"

/* Node packet: id, ncomp, interface, spider, attach, keep, eq[CMS_MAX_COMP]. */
#define CMS_NODE_INTS (6 + CMS_MAX_COMP)
/* Element packet header: type, prop, id, ord, nen, kc; then dep[nen], node[nen], eq[kc nen]. */
#define CMS_ELEM_HEAD 6

/* Packets sent to each rank, built on the mesh rank. */
typedef struct {
  PetscMPIInt *nint, *nreal; /* per rank: node ints/reals */
  PetscMPIInt *eint, *ereal; /* per rank: element ints/reals */
  PetscInt    *node_buf_i;   /* nodes in new order (CMS_NODE_INTS each) */
  PetscReal   *node_buf_r;   /* coords */
  PetscInt    *elem_buf_i;   /* elements (CMS_ELEM_HEAD + nen (2 + kc) each) */
  PetscReal   *elem_buf_r;   /* coords[3 nen] */
  PetscInt     globals[9];   /* nnodes, neq, nfixed, nboundary, nelems, nbeams, npoints, nlag, nparts */
  PetscInt    *node_count, *eq_count;
  PetscInt     type_count[CMS_ELEM_NTYPES];
  PetscReal    point_mass;   /* total of the point masses */
} RootPackets;

/* The state of the build on the mesh rank. */
typedef struct {
  const CmsMesh   *mesh;
  PetscMPIInt      size;
  PetscInt         nn0, nn, nsp, npoints, max_id; /* mesh nodes, all nodes (spider nodes added) */
  PetscInt        *sp_node;                       /* [nsp] each spider's independent node */
  const CmsGroup **sp_grp;                        /* [nsp] each spider's group */
  PetscInt        *ids, *ncomp, *dep, *attach, *fixmask, *pm_of, *in_sp, *keep; /* [nn] */
  PetscBool       *iface;
  PetscReal       *xyz;
  PetscReal      **rbe3_w;                        /* [nsp] RBE3 weights of the group's nodes, [nnodes][3] per translation component */
  PetscInt         ne, *eptr, *eind;              /* solids, beams and shells as CSR of nodes */
  PetscMPIInt     *epart, *npart;                 /* ranks of elements and nodes */
  PetscInt        *newidx, *order, *node_eq;      /* new numbering, its inverse, equations */
  PetscInt         neq, nfixed, nbound, nlag;
} RootBuild;

PetscErrorCode RootBuildPackets(CmsModel model, const CmsMesh *mesh, PetscMPIInt size, RootPackets *P);
PetscErrorCode ElementPackets(CmsModel model, RootBuild *B, RootPackets *P);
PetscErrorCode RootPacketsDestroy(RootPackets *P);
PetscErrorCode CmsModelShellsCheck(CmsModel model, const CmsMesh *mesh);
PetscErrorCode CmsModelShellMassesFromOptions(CmsModel model);

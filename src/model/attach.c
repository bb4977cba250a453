/* Attachment points and non-solid parts of the model, from options: RBE2 and RBE3 spiders
   (-spider group:rbe2,group:rbe3,...), beams (-beams group,... with -beam_<group>_A ...) and point masses
   (-pointmass group,... with -pointmass_<group>_m ...); and the element transformation that
   eliminates the dependent nodes of RBE2 spiders. */
#include <ctype.h>
#include "flexcms/private/modelimpl.h"

PetscInt CmsElemKernelComp(CmsElemType type, PetscInt node_ncomp)
{
  if (type == CMS_ELEM_BEAM2 || type == CMS_ELEM_TRI3 || type == CMS_ELEM_QUAD4) return 6;
  if (type == CMS_ELEM_POINT) return node_ncomp;
  return 3;
}

static PetscErrorCode GetGroupReal(const char prefix[], const char group[], const char field[], PetscReal *v, PetscBool *set)
{
  char on[CMS_NAME_LEN], opt[CMS_NAME_LEN + 64];

  PetscFunctionBeginUser;
  CmsOptionName(group, on, sizeof(on));
  PetscCall(PetscSNPrintf(opt, sizeof(opt), "-%s_%s_%s", prefix, on, field));
  PetscCall(PetscOptionsGetReal(NULL, NULL, opt, v, set));
  PetscFunctionReturn(0);
}

static PetscErrorCode GetGroupRealArray(const char prefix[], const char group[], const char field[], PetscInt n, PetscReal v[], PetscBool *set)
{
  char      on[CMS_NAME_LEN], opt[CMS_NAME_LEN + 64];
  PetscInt  got = n + 1; /* room for one more: a value too many is an error, not dropped */
  PetscReal buf[16];

  PetscFunctionBeginUser;
  PetscCheck(n < 16, PETSC_COMM_SELF, PETSC_ERR_PLIB, "too many values");
  CmsOptionName(group, on, sizeof(on));
  PetscCall(PetscSNPrintf(opt, sizeof(opt), "-%s_%s_%s", prefix, on, field));
  PetscCall(PetscOptionsGetRealArray(NULL, NULL, opt, buf, &got, set));
  PetscCheck(!*set || got == n, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "%s takes %" PetscInt_FMT " comma-separated values, got %s%" PetscInt_FMT, opt, n, got > n ? "more than " : "", got > n ? n : got);
  for (PetscInt k = 0; *set && k < n; k++) {
    PetscCheck(!PetscIsInfOrNanReal(buf[k]), PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "%s: value %" PetscInt_FMT " is not a finite number", opt, k + 1);
    v[k] = buf[k];
  }
  PetscFunctionReturn(0);
}

/* -spider_<group>_weights of spider i: uniform, area, or a list of weight groups g1:w1,g2:w2,...
   (a node's weight is the sum of the weights of the groups it is in; the weight follows the last
   colon, so that group names may hold colons), each optionally restricted to some translation
   components, g1:w1:xy (a Nastran RBE3 Ci of 12). */
static PetscErrorCode SpiderWeightsSetFromOptions(CmsModel model, PetscInt i)
{
  CmsSpider     *sp = &model->spiders[i];
  const PetscInt cap = 65536;
  char           on[CMS_NAME_LEN], opt[CMS_NAME_LEN + 64], **v;
  PetscInt       n = cap + 1; /* room for one more: a value too many is an error, not dropped */
  PetscBool      got, uni = PETSC_TRUE, area = PETSC_FALSE;

  PetscFunctionBeginUser;
  sp->weights = CMS_RBE3_UNIFORM;
  CmsOptionName(sp->group, on, sizeof(on));
  PetscCall(PetscSNPrintf(opt, sizeof(opt), "-spider_%s_weights", on));
  PetscCall(PetscMalloc1(n, &v));
  PetscCall(PetscOptionsGetStringArray(NULL, NULL, opt, v, &n, &got));
  if (!got) {
    PetscCall(PetscFree(v));
    PetscFunctionReturn(0);
  }
  if (n == 1) {
    PetscCall(PetscStrcasecmp(v[0], "uniform", &uni));
    PetscCall(PetscStrcasecmp(v[0], "area", &area));
  } else uni = PETSC_FALSE;
  if (uni || area) sp->weights = area ? CMS_RBE3_AREA : CMS_RBE3_UNIFORM;
  else {
    CmsRbe3WeightGroup *ng;
    PetscCheck(n <= cap, model->comm, PETSC_ERR_USER_INPUT, "%s: more than %" PetscInt_FMT " weight groups", opt, cap);
    PetscCall(PetscMalloc1(model->nrbe3w + n, &ng));
    if (model->nrbe3w) PetscCall(PetscArraycpy(ng, model->rbe3w, model->nrbe3w));
    PetscCall(PetscFree(model->rbe3w));
    model->rbe3w = ng;
    for (PetscInt k = 0; k < n; k++) {
      CmsRbe3WeightGroup *g     = &model->rbe3w[model->nrbe3w++];
      char               *colon = strrchr(v[k], ':'), *end = NULL;
      g->mask                   = 7;
      /* group:weight:components, the components a word of x, y, z */
      if (colon && colon[1] && strspn(colon + 1, "xyzXYZ") == strlen(colon + 1)) {
        char *prev;
        *colon = 0;
        prev   = strrchr(v[k], ':');
        PetscCheck(prev, model->comm, PETSC_ERR_USER_INPUT, "%s: entry %" PetscInt_FMT " \"%s:%s\" is not group:weight:components", opt, k + 1, v[k], colon + 1);
        g->mask = 0;
        for (const char *c = colon + 1; *c; c++) g->mask |= 1 << (tolower((unsigned char)*c) - 'x');
        colon = prev;
      }
      PetscCheck(colon || n > 1, model->comm, PETSC_ERR_USER_INPUT, "%s %s: unknown RBE3 weighting (use uniform, area, or a list of weight groups g1:w1,g2:w2,...)", opt, v[k]);
      if (colon) {
        *colon = 0;
        g->w   = strtod(colon + 1, &end);
      }
      PetscCheck(colon && colon > v[k] && end != colon + 1 && !*end, model->comm, PETSC_ERR_USER_INPUT, "%s: entry %" PetscInt_FMT " \"%s%s%s\" is not group:weight (give uniform, area, or a list of weight groups g1:w1,g2:w2,...)", opt, k + 1, v[k], colon ? ":" : "", colon ? colon + 1 : "");
      PetscCheck(g->w >= 0 && PetscIsNormalReal(g->w + 1), model->comm, PETSC_ERR_USER_INPUT, "%s: weight %s of group \"%s\" is negative or not a finite number", opt, colon + 1, v[k]);
      PetscCheck(strlen(v[k]) < CMS_NAME_LEN, model->comm, PETSC_ERR_USER_INPUT, "%s: group name \"%s\" too long", opt, v[k]);
      PetscCall(PetscStrncpy(g->group, v[k], CMS_NAME_LEN));
      g->spider = i;
    }
    sp->weights = CMS_RBE3_GROUPS;
  }
  for (PetscInt k = 0; k < n; k++) PetscCall(PetscFree(v[k]));
  PetscCall(PetscFree(v));
  PetscCheck(sp->type == CMS_SPIDER_RBE3, model->comm, PETSC_ERR_USER_INPUT, "%s: weights apply to RBE3 spiders only (-spider %s:rbe3)", opt, sp->group);
  PetscFunctionReturn(0);
}

/* Names (before the mesh is read): -spider, -beams, -pointmass. */
PetscErrorCode CmsModelAttachmentsSetFromOptions(CmsModel model)
{
  char     *specs[256];
  PetscInt  n = 256;
  PetscBool set;

  PetscFunctionBeginUser;
  PetscOptionsBegin(model->comm, NULL, "flexcms attachments, beams, point masses", NULL);
  PetscCall(PetscOptionsStringArray("-spider", "Spiders: group[:rbe2|rbe3],...: a 6-DOF attachment node tied rigidly (rbe2) or by the weighted average (rbe3, -spider_<group>_weights uniform|area|g1:w1,g2:w2,...) to the group's nodes (-spider_<group>_point x,y,z or -spider_<group>_node tag; default: the (weighted) centroid)", NULL, specs, &n, &set));
  if (set) {
    PetscCall(PetscFree(model->spiders));
    PetscCall(PetscCalloc1(n, &model->spiders));
    model->nspiders = n;
    for (PetscInt i = 0; i < n; i++) {
      CmsSpider *sp    = &model->spiders[i];
      char      *colon = strrchr(specs[i], ':');
      PetscBool  rbe2 = PETSC_TRUE, rbe3 = PETSC_FALSE;

      /* group names may hold colons ("rbe2:101"): a type follows the last one only when it
         is not a number (the id of such a name) */
      if (colon && colon[1] && strspn(colon + 1, "0123456789") == strlen(colon + 1)) colon = NULL;
      if (colon) {
        *colon = 0;
        PetscCall(PetscStrcasecmp(colon + 1, "rbe2", &rbe2));
        PetscCall(PetscStrcasecmp(colon + 1, "rbe3", &rbe3));
        PetscCheck(rbe2 || rbe3, model->comm, PETSC_ERR_USER_INPUT, "-spider %s:%s: unknown spider type (use rbe2 or rbe3)", specs[i], colon + 1);
      }
      PetscCall(PetscStrncpy(sp->group, specs[i], CMS_NAME_LEN));
      sp->type      = rbe3 ? CMS_SPIDER_RBE3 : CMS_SPIDER_RBE2;
      sp->mesh_node = -1;
      for (PetscInt j = 0; j < i; j++) {
        PetscBool same;
        PetscCall(PetscStrcmp(model->spiders[j].group, sp->group, &same));
        PetscCheck(!same, model->comm, PETSC_ERR_USER_INPUT, "-spider: group \"%s\" given twice", sp->group);
      }
      PetscCall(PetscFree(specs[i]));
    }
  }
  n = 256;
  PetscCall(PetscOptionsStringArray("-beams", "Beam groups: physical groups of 2-node line elements (section by -beam_<group>_A, _Iy, _Iz, _J, _v, _ky, _kz)", NULL, specs, &n, &set));
  if (set) {
    PetscCall(PetscFree(model->beamgroups));
    PetscCall(PetscCalloc1(n, &model->beamgroups));
    model->nbeamgroups = n;
    for (PetscInt i = 0; i < n; i++) {
      PetscCall(PetscStrncpy(model->beamgroups[i].group, specs[i], CMS_NAME_LEN));
      PetscCall(PetscFree(specs[i]));
    }
  }
  n = 256;
  PetscCall(PetscOptionsStringArray("-pointmass", "Point-mass groups: mass -pointmass_<group>_m, inertia -pointmass_<group>_inertia Ixx,Iyy,Izz,Ixy,Iyz,Ixz about the mass centre and its offset from the node -pointmass_<group>_offset x,y,z, on every node of the group", NULL, specs, &n, &set));
  if (set) {
    PetscCall(PetscFree(model->pmgroups));
    PetscCall(PetscCalloc1(n, &model->pmgroups));
    model->npmgroups = n;
    for (PetscInt i = 0; i < n; i++) {
      PetscCall(PetscStrncpy(model->pmgroups[i].group, specs[i], CMS_NAME_LEN));
      PetscCall(PetscFree(specs[i]));
    }
  }
  PetscOptionsEnd();

  /* per-group values */
  PetscCall(PetscFree(model->rbe3w));
  model->nrbe3w = 0;
  for (PetscInt i = 0; i < model->nspiders; i++) {
    CmsSpider *sp = &model->spiders[i];
    PetscInt   tag;
    PetscBool  set_node;

    PetscCall(GetGroupRealArray("spider", sp->group, "point", 3, sp->x, &sp->has_point));
    PetscCall(SpiderWeightsSetFromOptions(model, i));
    {
      char on[CMS_NAME_LEN], name[CMS_NAME_LEN + 32];
      CmsOptionName(sp->group, on, sizeof(on));
      PetscCall(PetscSNPrintf(name, sizeof(name), "spider_%s_node", on));
      PetscCall(CmsOptionsGetIntInRange(model->comm, NULL, name, 1, PETSC_MAX_INT, &tag, &set_node)); /* a mesh node tag */
    }
    if (set_node) {
      PetscCheck(!sp->has_point, model->comm, PETSC_ERR_USER_INPUT, "spider \"%s\": give -spider_%s_point or -spider_%s_node, not both", sp->group, sp->group, sp->group);
      sp->mesh_node = tag;
    }
  }
  for (PetscInt i = 0; i < model->nbeamgroups; i++) {
    CmsBeamGroup *b = &model->beamgroups[i];
    const char   *f[4] = {"A", "Iy", "Iz", "J"};
    PetscReal    *v[4] = {&b->sec.A, &b->sec.Iy, &b->sec.Iz, &b->sec.J};
    PetscBool     got;

    for (PetscInt k = 0; k < 4; k++) {
      *v[k] = 0;
      PetscCall(GetGroupReal("beam", b->group, f[k], v[k], &got));
      PetscCheck(got && *v[k] > 0 && PetscIsNormalReal(*v[k]), model->comm, PETSC_ERR_USER_INPUT, "beam group \"%s\": section property %s missing or not positive (give -beam_%s_%s)", b->group, f[k], b->group, f[k]);
    }
    b->sec.ky = b->sec.kz = 0;
    PetscCall(GetGroupReal("beam", b->group, "ky", &b->sec.ky, &got));
    PetscCall(GetGroupReal("beam", b->group, "kz", &b->sec.kz, &got));
    PetscCheck(b->sec.ky >= 0 && b->sec.kz >= 0, model->comm, PETSC_ERR_USER_INPUT, "beam group \"%s\": shear factors must be non-negative (0: Euler-Bernoulli)", b->group);
    b->sec.v[0] = 0;
    b->sec.v[1] = 0;
    b->sec.v[2] = 1;
    PetscCall(GetGroupRealArray("beam", b->group, "v", 3, b->sec.v, &b->has_v));
    PetscCheck(b->has_v || b->sec.Iy == b->sec.Iz, model->comm, PETSC_ERR_USER_INPUT, "beam group \"%s\": Iy != Iz needs the orientation vector -beam_%s_v x,y,z", b->group, b->group);
  }
  for (PetscInt i = 0; i < model->npmgroups; i++) {
    CmsPointMassGroup *p = &model->pmgroups[i];
    PetscReal          in[6] = {0, 0, 0, 0, 0, 0};
    PetscBool          got;

    p->m = -1;
    PetscCall(GetGroupReal("pointmass", p->group, "m", &p->m, &got));
    PetscCheck(got && p->m >= 0 && PetscIsNormalReal(p->m + 1), model->comm, PETSC_ERR_USER_INPUT, "point-mass group \"%s\": mass missing or negative (give -pointmass_%s_m)", p->group, p->group);
    PetscCall(GetGroupRealArray("pointmass", p->group, "inertia", 6, in, &got));
    p->inertia[0] = in[0];
    p->inertia[4] = in[1];
    p->inertia[8] = in[2];
    p->inertia[1] = p->inertia[3] = in[3];
    p->inertia[5] = p->inertia[7] = in[4];
    p->inertia[2] = p->inertia[6] = in[5];
    p->offset[0] = p->offset[1] = p->offset[2] = 0;
    PetscCall(GetGroupRealArray("pointmass", p->group, "offset", 3, p->offset, &got));
  }
  PetscFunctionReturn(0);
}

/* T (nk x ng, row-major): kernel DOFs of element e in terms of its assembled DOFs. Independent
   nodes map one to one (in order); a node depending on spider s follows it rigidly,
   u = u_s + theta_s x r (r = x_node - x_s), i.e. u_i = u_s,i + eps_ijk theta_s,j r_k, and
   theta = theta_s. The spiders' 6 DOFs come after the independent nodes' DOFs, in the order of
   first appearance in the element. */
PetscErrorCode CmsModelElementTransform(CmsModel model, PetscInt e, PetscInt nk, PetscInt ng, PetscReal T[])
{
  PetscInt        nen = model->elem_ptr[e + 1] - model->elem_ptr[e], row = 0, col = 0, nsp = 0, sp_list[CMS_ELEM_MAX_NODES];
  const PetscInt *dep = &model->elem_dep[model->elem_ptr[e]];
  PetscInt        kc  = (model->elem_kptr[e + 1] - model->elem_kptr[e]) / nen;

  PetscFunctionBeginUser;
  PetscCall(PetscArrayzero(T, nk * ng));
  /* independent nodes first */
  for (PetscInt a = 0; a < nen; a++)
    if (dep[a] < 0) col += kc;
  for (PetscInt a = 0, c0 = 0; a < nen; a++) {
    if (dep[a] < 0) {
      for (PetscInt c = 0; c < kc; c++) T[(a * kc + c) * ng + c0 + c] = 1.0;
      c0 += kc;
    } else {
      PetscInt k, off;
      for (k = 0; k < nsp; k++)
        if (sp_list[k] == dep[a]) break;
      if (k == nsp) sp_list[nsp++] = dep[a];
      off = col + 6 * k;
      {
        const PetscReal *xs = model->spiders[dep[a]].x, *xa = &model->elem_coords[3 * (model->elem_ptr[e] + a)];
        const PetscReal  r[3] = {xa[0] - xs[0], xa[1] - xs[1], xa[2] - xs[2]};
        for (PetscInt i = 0; i < 3; i++) {
          PetscInt j = (i + 1) % 3, l = (i + 2) % 3; /* eps_ijl = 1, eps_ilj = -1 */
          T[(a * kc + i) * ng + off + i]     = 1.0;
          T[(a * kc + i) * ng + off + 3 + j] = r[l];
          T[(a * kc + i) * ng + off + 3 + l] = -r[j];
          if (kc == 6) T[(a * kc + 3 + i) * ng + off + 3 + i] = 1.0;
        }
      }
    }
  }
  (void)row;
  PetscCheck(col + 6 * nsp == ng, PETSC_COMM_SELF, PETSC_ERR_PLIB, "element transformation: %" PetscInt_FMT " assembled DOFs, expected %" PetscInt_FMT, ng, col + 6 * nsp);
  PetscFunctionReturn(0);
}

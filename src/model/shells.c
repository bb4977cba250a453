/* Flat shell groups of the model (docs/user/shells.md): declared by CmsModelAddShellGroup or by
   options (-shells group,... with -shell_<group>_t), and the checks of the shell elements on the
   mesh rank: every shell group has elements, every element has a valid geometry (degenerate and
   folded elements are errors naming the element), warped quads are reported, and surface
   groups that are neither shells nor used as node sets are reported (their elements carry no
   stiffness and no mass). */
#include "setupimpl.h"

/* The thickness and the ratios of a shell section (the kernel checks them again per element). */
static const char *const CmsShellMassNames[] = {"consistent", "lumped"};

static PetscErrorCode CheckSection(MPI_Comm comm, const char group[], const CmsShellSection *sec)
{
  char on[CMS_NAME_LEN];

  PetscFunctionBeginUser;
  CmsOptionName(group, on, sizeof(on));
  PetscCheck(sec->t > 0 && PetscIsNormalReal(sec->t), comm, PETSC_ERR_USER_INPUT, "shell group \"%s\": thickness %g must be positive (-shell_%s_t)", group, (double)sec->t, on);
  PetscCheck(sec->bend_ratio > 0 && PetscIsNormalReal(sec->bend_ratio), comm, PETSC_ERR_USER_INPUT, "shell group \"%s\": bending ratio 12I/t^3 = %g must be positive", group, (double)sec->bend_ratio);
  PetscCheck(sec->shear_ratio >= 0 && !PetscIsInfOrNanReal(sec->shear_ratio), comm, PETSC_ERR_USER_INPUT, "shell group \"%s\": shear ratio ts/t = %g must not be negative", group, (double)sec->shear_ratio);
  PetscFunctionReturn(0);
}

PetscErrorCode CmsModelAddShellGroupSection(CmsModel model, const char group[], const CmsShellSection *sec)
{
  PetscInt k;

  PetscFunctionBeginUser;
  PetscCheck(group && group[0], model->comm, PETSC_ERR_USER_INPUT, "shell group: empty group name");
  PetscCall(CheckSection(model->comm, group, sec));
  for (k = 0; k < model->nshellgroups; k++) {
    PetscBool same;
    PetscCall(PetscStrcmp(model->shellgroups[k].group, group, &same));
    if (same) break;
  }
  if (k == model->nshellgroups) {
    CmsShellGroup *g;
    PetscCall(PetscMalloc1(model->nshellgroups + 1, &g));
    if (model->nshellgroups) PetscCall(PetscArraycpy(g, model->shellgroups, model->nshellgroups));
    PetscCall(PetscFree(model->shellgroups));
    model->shellgroups = g;
    model->nshellgroups++;
  }
  PetscCall(PetscMemzero(&model->shellgroups[k], sizeof(CmsShellGroup)));
  PetscCall(PetscStrncpy(model->shellgroups[k].group, group, CMS_NAME_LEN));
  model->shellgroups[k].sec = *sec;
  model->shellgroups[k].mat = -1; /* the group's material, found at set-up */
  PetscFunctionReturn(0);
}

PetscErrorCode CmsModelAddShellGroup(CmsModel model, const char group[], PetscReal t)
{
  CmsShellSection sec;

  PetscFunctionBeginUser;
  CmsShellSectionDefault(t, &sec);
  PetscCall(CmsModelAddShellGroupSection(model, group, &sec));
  PetscFunctionReturn(0);
}

/* -shells group,... with the required -shell_<group>_t of each, and -shell_warp_limit. */
PetscErrorCode CmsModelShellsSetFromOptions(CmsModel model)
{
  char     *specs[256];
  PetscInt  n = 256, mass = 0;
  PetscBool set, mset;

  PetscFunctionBeginUser;
  if (model->shell_warp_limit <= 0) model->shell_warp_limit = 10.0;
  PetscOptionsBegin(model->comm, NULL, "flexcms shells", NULL);
  PetscCall(PetscOptionsStringArray("-shells", "Shell groups: physical groups of 3-node triangles and 4-node quadrangles that are flat shells (6 DOF per node; thickness -shell_<group>_t, material -material_<group>_E ...)", NULL, specs, &n, &set));
  PetscCall(PetscOptionsName("-shell_<group>_t", "Thickness of the shells of one group (required, > 0)", NULL, NULL));
  PetscCall(PetscOptionsReal("-shell_warp_limit", "Warping angle (degrees) of a quad shell above which a warning names the element", NULL, model->shell_warp_limit, &model->shell_warp_limit, NULL));
  PetscCall(PetscOptionsEList("-shell_mass", "Mass of every shell group: consistent, or lumped (diagonal: rho t and rho t^3/12 times each node's share of the area)", NULL, CmsShellMassNames, 2, CmsShellMassNames[model->shell_mass_lumped ? 1 : 0], &mass, &mset));
  PetscCall(PetscOptionsName("-shell_<group>_mass", "Mass of one shell group (consistent, lumped), overriding -shell_mass", NULL, NULL));
  PetscOptionsEnd();
  if (mset) model->shell_mass_lumped = (PetscBool)(mass == 1);
  PetscCheck(model->shell_warp_limit > 0 && model->shell_warp_limit <= 90, model->comm, PETSC_ERR_USER_INPUT, "-shell_warp_limit %g: use an angle in (0, 90] degrees", (double)model->shell_warp_limit);
  if (!set) PetscFunctionReturn(0);
  for (PetscInt i = 0; i < n; i++) {
    char      on[CMS_NAME_LEN], opt[CMS_NAME_LEN + 32];
    PetscReal t = 0;
    PetscBool got;

    for (PetscInt j = 0; j < i; j++) {
      PetscBool same;
      PetscCall(PetscStrcmp(specs[i], specs[j], &same));
      PetscCheck(!same, model->comm, PETSC_ERR_USER_INPUT, "-shells: group \"%s\" given twice", specs[i]);
    }
    CmsOptionName(specs[i], on, sizeof(on));
    PetscCall(PetscSNPrintf(opt, sizeof(opt), "-shell_%s_t", on));
    PetscCall(PetscOptionsGetReal(NULL, NULL, opt, &t, &got));
    PetscCheck(got, model->comm, PETSC_ERR_USER_INPUT, "shell group \"%s\": no thickness (give %s)", specs[i], opt);
    PetscCheck(t > 0 && PetscIsNormalReal(t), model->comm, PETSC_ERR_USER_INPUT, "shell group \"%s\": thickness %s %g must be positive", specs[i], opt, (double)t);
    PetscCall(CmsModelAddShellGroup(model, specs[i], t));
    PetscCall(PetscFree(specs[i]));
  }
  PetscFunctionReturn(0);
}

/* Whether any list of the model names the group (supports, interfaces, spiders, beams, shells,
   point masses, the groups a layer above keeps). */
static PetscErrorCode GroupUsed(CmsModel model, const char name[], PetscBool *used)
{
  PetscBool same = PETSC_FALSE;

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < model->nsupports && !same; i++) PetscCall(PetscStrcmp(model->supports[i].group, name, &same));
  for (PetscInt i = 0; i < model->ninterfaces && !same; i++) PetscCall(PetscStrcmp(model->interfaces[i], name, &same));
  for (PetscInt i = 0; i < model->nspiders && !same; i++) PetscCall(PetscStrcmp(model->spiders[i].group, name, &same));
  for (PetscInt i = 0; i < model->nbeamgroups && !same; i++) PetscCall(PetscStrcmp(model->beamgroups[i].group, name, &same));
  for (PetscInt i = 0; i < model->nshellgroups && !same; i++) PetscCall(PetscStrcmp(model->shellgroups[i].group, name, &same));
  for (PetscInt i = 0; i < model->npmgroups && !same; i++) PetscCall(PetscStrcmp(model->pmgroups[i].group, name, &same));
  if (!same && model->keep_groups[0]) { /* comma-separated, blanks around the names */
    const char *c = model->keep_groups;
    size_t      l = strlen(name);
    while (*c && !same) {
      const char *e;
      while (*c == ',' || *c == ' ') c++;
      e = c;
      while (*e && *e != ',') e++;
      {
        const char *t = e;
        while (t > c && t[-1] == ' ') t--;
        same = (PetscBool)((size_t)(t - c) == l && !strncmp(c, name, l));
      }
      c = e;
    }
  }
  *used = same;
  PetscFunctionReturn(0);
}

/* Surface (2D) groups that are neither shells nor named by any option: a warning naming each.
   Their elements are not part of the model; a group with nodes on no element of the model is
   certainly a surface mesh whose stiffness and mass are missing (-shells forgotten), one whose
   nodes all lie on the model is most likely a face set of the solids. A warning, not an error:
   Gmsh models commonly carry face groups that a given run does not use. */
static PetscErrorCode WarnUnusedSurfaceGroups(CmsModel model, const CmsMesh *mesh)
{
  PetscFunctionBeginUser;
  if (model->deck_report) PetscFunctionReturn(0); /* a deck's sets are node and element sets, and its shell cards are shells */
  for (PetscInt g = 0; g < mesh->ngroups; g++) {
    const CmsGroup *grp  = &mesh->groups[g];
    PetscBool       used = PETSC_FALSE;

    if (grp->dim != 2) continue;
    PetscCall(GroupUsed(model, grp->name, &used));
    if (used) continue;
    if (grp->ndropped)
      PetscCall(PetscFPrintf(PETSC_COMM_SELF, PETSC_STDERR, "flexcms: warning: surface group \"%s\" of mesh %s is not in the model: %" PetscInt_FMT " of its %" PetscInt_FMT " nodes lie on no model element, so its elements carry no stiffness and no mass; name it in -shells (with -shell_<group>_t) if it is a shell\n", grp->name, model->mesh_path, grp->ndropped, grp->ndropped + grp->nnodes));
    else
      PetscCall(PetscFPrintf(PETSC_COMM_SELF, PETSC_STDERR, "flexcms: warning: surface group \"%s\" of mesh %s is not used: its elements are not shells (-shells) and it is no support, interface, spider or other node set; it adds no stiffness and no mass\n", grp->name, model->mesh_path));
  }
  PetscFunctionReturn(0);
}

/* On the mesh rank, before the partition: every shell group has shell elements, every shell
   element a valid geometry (the kernel's frame: degenerate, re-entrant or folded elements are
   input errors naming the element), and quads warped above the limit are reported once with
   their count and the worst one. */
/* The mass of each shell group: -shell_<group>_mass, else lumped with -shell_mass lumped, else
   the section's as declared (consistent unless a program declared it lumped). Collective: every
   rank reads the options (once every group is declared, the deck's included). */
PetscErrorCode CmsModelShellMassesFromOptions(CmsModel model)
{
  PetscFunctionBeginUser;
  for (PetscInt b = 0; b < model->nshellgroups; b++) {
    char      on[CMS_NAME_LEN], opt[CMS_NAME_LEN + 32];
    PetscInt  k;
    PetscBool got;

    CmsOptionName(model->shellgroups[b].group, on, sizeof(on));
    PetscCall(PetscSNPrintf(opt, sizeof(opt), "-shell_%s_mass", on));
    PetscCall(PetscOptionsGetEList(NULL, NULL, opt, CmsShellMassNames, 2, &k, &got));
    if (got) model->shellgroups[b].sec.lumped = (PetscBool)(k == 1);
    else if (model->shell_mass_lumped) model->shellgroups[b].sec.lumped = PETSC_TRUE;
  }
  PetscFunctionReturn(0);
}

PetscErrorCode CmsModelShellsCheck(CmsModel model, const CmsMesh *mesh)
{
  PetscInt  nwarp = 0, worst = -1;
  PetscReal wmax  = 0;

  PetscFunctionBeginUser;
  for (PetscInt b = 0; b < model->nshellgroups; b++) {
    PetscInt g, ns = 0;
    PetscCall(CmsMeshFindGroup(mesh, model->shellgroups[b].group, &g));
    PetscCheck(g >= 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "-shells group \"%s\" is not a physical group of mesh %s", model->shellgroups[b].group, model->mesh_path);
    for (PetscInt e = 0; e < mesh->nshells; e++) ns += mesh->shell_group[e] == g;
    PetscCheck(ns > 0, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "-shells group \"%s\" of mesh %s has no 3-node triangles or 4-node quadrangles", model->shellgroups[b].group, model->mesh_path);
  }
  for (PetscInt e = 0; e < mesh->nshells; e++) {
    PetscInt       nen = mesh->shell_type[e] == CMS_ELEM_TRI3 ? 3 : 4;
    PetscReal      x[12], warp = 0;
    PetscErrorCode ierr;

    for (PetscInt a = 0; a < nen; a++)
      for (PetscInt d = 0; d < 3; d++) x[3 * a + d] = mesh->coords[3 * mesh->shell_nodes[4 * e + a] + d];
    ierr = CmsElemShellFrame(mesh->shell_type[e], x, NULL, NULL, NULL, &warp);
    PetscCheck(!ierr, PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "shell element %" PetscInt_FMT " (%s) of group \"%s\" in mesh %s is degenerate or folded (see above)", mesh->shell_ids[e], CmsElemTypeNames[mesh->shell_type[e]], mesh->groups[mesh->shell_group[e]].name, model->mesh_path);
    if (warp > model->shell_warp_limit) {
      nwarp++;
      if (warp > wmax) {
        wmax  = warp;
        worst = e;
      }
    }
  }
  if (nwarp)
    PetscCall(PetscFPrintf(PETSC_COMM_SELF, PETSC_STDERR, "flexcms: warning: %" PetscInt_FMT " quad shell element(s) of mesh %s are warped by more than %g degrees (-shell_warp_limit), the most element %" PetscInt_FMT " of group \"%s\" by %.3g degrees; a warped quad is projected onto its mean plane with rigid links, which is accurate for small warping only: refine the mesh or use triangles there\n", nwarp,
                           model->mesh_path, (double)model->shell_warp_limit, mesh->shell_ids[worst], mesh->groups[mesh->shell_group[worst]].name, (double)wmax));
  PetscCall(WarnUnusedSurfaceGroups(model, mesh));
  PetscFunctionReturn(0);
}

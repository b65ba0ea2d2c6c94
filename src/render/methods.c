/* The table of methods, by name. Only tools use it: naming a method here links
** it, so firmware refers to &pl_method_... directly. */
#include "../core.h"

static const pl_method *const methods[] = {
	&pl_method_hybrid,
	&pl_method_watkins,
	&pl_method_zbuffer,
	&pl_method_warnock,
	&pl_method_nns,
	&pl_method_catmull,
	&pl_method_pixel,
	&pl_method_blend,
	&pl_method_blinn,
	&pl_method_whitted,
	&pl_method_catmull_newell,
	&pl_method_raytrace,        /* last: ray tracing is never a default choice */
};

#define NMETHODS (sizeof methods / sizeof methods[0])

const pl_method *pl_method_at(unsigned i)
{
	return i < NMETHODS ? methods[i] : NULL;
}

const char *pl_method_name(const pl_method *m)
{
	return m ? m->name : "none";
}

const pl_method *pl_method_find(const char *name)
{
	unsigned i;
	for (i = 0; name && i < NMETHODS; i++)
		if (strcmp(methods[i]->name, name) == 0)
			return methods[i];
	return NULL;
}

/* The first method in table order that draws everything in the scene directly,
** else the first that draws polygons (patches are then diced). The table lists
** the preferred methods first. */
const pl_method *pl_method_for_scene(const pl_scene *s)
{
	unsigned i, need = 0;
	uint32_t k;
	for (k = 0; s && k < s->nobj; k++)
		need |= s->obj[k].mesh ? PL_M_MESHES : PL_M_PATCHES;
	if (need == PL_M_MESHES)
		for (i = 0; i < NMETHODS; i++)
			if ((methods[i]->flags & PL_M_MESHES) && !(methods[i]->flags & (PL_M_PATCHES | PL_M_SHADES)))
				return methods[i];
	/* (methods that shade everything themselves, the ray tracer, are never chosen) */
	for (i = 0; i < NMETHODS; i++)
		if ((methods[i]->flags & need) == need && !(methods[i]->flags & PL_M_SHADES))
			return methods[i];
	for (i = 0; i < NMETHODS; i++)
		if ((methods[i]->flags & PL_M_MESHES) && !(methods[i]->flags & PL_M_SHADES))
			return methods[i];
	return methods[0];
}

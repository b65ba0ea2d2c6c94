/* Polygons of mixed scenes for the patch scan-line methods (psurf.h). */
#include "psurf.h"

int ps_face_rows(const psurf *ps, const pl_object *o, uint32_t f, int32_t *y0, int32_t *y1)
{
	(void)ps; (void)o; (void)f; (void)y0; (void)y1;
	return PL_YSCAN_SKIP;
}

int ps_enter_face(psurf *ps, const pl_object *o, uint32_t f)
{
	(void)ps; (void)o; (void)f;
	return 0;
}

void ps_row_faces(psurf *ps)
{
	(void)ps;
}

void ps_retire_faces(psurf *ps)
{
	(void)ps;
}

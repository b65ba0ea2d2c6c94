/* Shading of the patch scan-line methods' fragment lines (psurf.h). */
#include "psurf.h"

void ps_shade_line(pl_frame *fr)
{
	(void)fr;
}

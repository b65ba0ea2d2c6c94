/* Shadow volumes resolved per scan line (Catmull's shadow patches): in progress. */
#include "vis.h"

static size_t volume_bytes(const pl_frame *fr)
{
	(void)fr;
	return 0;
}

static int volume_init(pl_frame *fr)
{
	(void)fr;
	return PL_ERR_UNSUPPORTED;
}

const pl_shadows pl_shadows_volume = { "volume", volume_bytes, volume_init };

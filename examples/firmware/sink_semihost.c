/* The sink while emulated: each line goes through semihosting into the file
** "<tag>.raw" in QEMU's working directory, at offset y * line_bytes, so the file
** is the frame in row order whatever the emission order (raster or interlaced),
** exactly as a panel's row-address command places a line. A board port replaces
** these four functions (see README.md). */
#include "fw.h"

static long fh = -1;
static size_t line_bytes;

int fw_sink_begin(const pl_frame_info *fi, const char *tag)
{
	char name[48];
	size_t i = 0;
	const char *ext = ".raw";
	while (tag[i] && i < sizeof name - 5) { name[i] = tag[i]; i++; }
	while (*ext) name[i++] = *ext++;
	name[i] = 0;
	line_bytes = fi->line_bytes;
	fh = fw_sh_open_wb(name);
	return fh < 0 ? PL_ERR_IO : 0;
}

int fw_sink_line(int32_t y, const uint8_t *px, size_t nbytes)
{
	if (fh < 0 || y < 0) return PL_ERR_IO;
	if (fw_sh_seek(fh, (uint32_t)((size_t)y * line_bytes)) != 0) return PL_ERR_IO;
	return fw_sh_write(fh, px, nbytes) == 0 ? 0 : PL_ERR_IO;
}

int fw_sink_sync(void)
{
	return 0;    /* semihosting writes are synchronous */
}

int fw_sink_end(void)
{
	if (fh >= 0) fw_sh_close(fh);
	fh = -1;
	return 0;
}

unsigned fw_sink_line_buffers(void)
{
	return 1;
}

/* Host tests of --port SPEC parsing (ports/open.c): bad words are PL_ERR_ARG with
** a message naming the part; devices that are not there give the port's error. */
#include <string.h>
#include "pltest.h"
#include "patchline.h"
#include "open.h"

static void test_specs(void)
{
	static const char *const bad[] = {
		"", "bogus", "fbdev,rotate=x", "fbdev:/dev/fb0,colour=1", "v4l2:", "v4l2:/dev/video1:upside",
		"v4l2:/dev/video1,std=secam", "gud:zz", "gud,format=rgb999", "spi:ssd1306,dev=/dev/spidev0.0,dc=1",
		"spi:st7789,dc=25", "spi:st7789,dev=/dev/spidev0.0", "spi:st7789,dev=/dev/spidev0.0,dc=1,offset=3",
		"spi:ili9341,dev=/dev/spidev0.0,dc=1,size=240"
	};
	pl_port_dev d;
	unsigned i;
	for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		int err = pl_port_open_spec(&d, bad[i], PL_ORDER_RASTER, NULL);
		CHECK_MSG(err == PL_ERR_ARG, "'%s' gave %d: %s", bad[i], err, d.msg);
		CHECK(d.msg[0] != '\0');
		CHECK_EQ(pl_port_close_spec(&d), 0);
	}
	CHECK_EQ(pl_port_open_spec(&d, "fbdev:/nonexistent/fb3,rotate=90", PL_ORDER_RASTER, NULL), PL_ERR_NODEV);
	CHECK(strstr(d.msg, "/nonexistent/fb3") != NULL);
	CHECK_EQ(pl_port_open_spec(&d, "v4l2:/nonexistent/video3:alternate,std=ntsc,format=uyvy", PL_ORDER_RASTER, NULL),
	         PL_ERR_NODEV);
	CHECK_EQ(pl_port_open_spec(&d, "spi:st7789,dev=/nonexistent/spidev0.0,dc=25,reset=24,bl=18,size=240x240,"
	                           "offset=0,80,rotate=90", PL_ORDER_RASTER, NULL), PL_ERR_NODEV);
	CHECK(strstr(d.msg, "spidev0.0") != NULL);
	CHECK(strlen(pl_port_spec_help()) > 200);
}

int main(void)
{
	RUN(test_specs);
	return pl_test_report();
}

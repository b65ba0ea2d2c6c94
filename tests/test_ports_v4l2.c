/* Host tests of ports/v4l2's buffer layouts: SEQ_TB / SEQ_BT put one field's rows
** in the top half of the buffer and the other's below (vivid accepts SEQ_TB but
** never loops it back, so the layout is proved here and, on the real buffer the
** port queued, in the VM), INTERLACED and NONE keep rows, ALTERNATE halves them;
** field names; open errors without a device. */
#include <string.h>
#include "pltest.h"
#include "patchline.h"
#include "patchline/v4l2.h"

static void test_seq_layouts(void)
{
	int32_t heights[4] = { 480, 576, 7, 1 }, k;
	for (k = 0; k < 4; k++) {
		int32_t h = heights[k], y, first_tb = (h + 1) / 2, first_bt = h / 2;
		static unsigned char seen_tb[600], seen_bt[600];
		int bad = 0;
		memset(seen_tb, 0, sizeof seen_tb);
		memset(seen_bt, 0, sizeof seen_bt);
		for (y = 0; y < h; y++) {
			int32_t tb = pl_v4l2_buffer_row(PL_V4L2_FIELD_SEQ_TB, h, y);
			int32_t bt = pl_v4l2_buffer_row(PL_V4L2_FIELD_SEQ_BT, h, y);
			if (tb < 0 || tb >= h || seen_tb[tb]++ || bt < 0 || bt >= h || seen_bt[bt]++)
				bad++;
			/* top field (even rows) first for SEQ_TB, in order */
			if ((y % 2 == 0) != (tb < first_tb) || (y % 2 == 0 && tb != y / 2))
				bad++;
			/* bottom field (odd rows) first for SEQ_BT */
			if ((y % 2 == 1) != (bt < first_bt) || (y % 2 == 1 && bt != y / 2))
				bad++;
		}
		CHECK_MSG(bad == 0, "height %d", (int)h);
	}
	CHECK_EQ(pl_v4l2_buffer_row(PL_V4L2_FIELD_SEQ_TB, 480, 1), 240);
	CHECK_EQ(pl_v4l2_buffer_row(PL_V4L2_FIELD_SEQ_BT, 480, 0), 240);
	CHECK_EQ(pl_v4l2_buffer_row(PL_V4L2_FIELD_INTERLACED, 480, 17), 17);
	CHECK_EQ(pl_v4l2_buffer_row(PL_V4L2_FIELD_NONE, 480, 17), 17);
	CHECK_EQ(pl_v4l2_buffer_row(PL_V4L2_FIELD_ALTERNATE, 480, 17), 8);
	CHECK_EQ(pl_v4l2_buffer_row(PL_V4L2_FIELD_ALTERNATE, 480, 16), 8);
}

static void test_names(void)
{
	pl_v4l2_field f;
	int i;
	for (i = 0; i <= PL_V4L2_FIELD_ALTERNATE; i++) {
		CHECK_EQ(pl_v4l2_field_parse(pl_v4l2_field_name((pl_v4l2_field)i), &f), 0);
		CHECK_EQ((int)f, i);
	}
	CHECK_EQ(pl_v4l2_field_parse("top", &f), PL_ERR_ARG);
	CHECK(pl_v4l2_field_name((pl_v4l2_field)99) == NULL);
}

static void test_open_errors(void)
{
	pl_v4l2 v;
	pl_v4l2_config c;
	pl_v4l2_config_default(&c);
	CHECK_EQ(pl_v4l2_open(&v, &c), PL_ERR_ARG);          /* no device */
	c.device = "/nonexistent/video5";
	CHECK_EQ(pl_v4l2_open(&v, &c), PL_ERR_NODEV);
	c.device = "/dev/null";
	CHECK_EQ(pl_v4l2_open(&v, &c), PL_ERR_UNSUPPORTED);
	CHECK(strstr(v.msg, "not a V4L2 device") != NULL);
	c.format = PL_FMT_GRAY4;                             /* no V4L2 equivalent */
	CHECK_EQ(pl_v4l2_open(&v, &c), PL_ERR_UNSUPPORTED);
	memset(&v, 0, sizeof v);
	CHECK_EQ(pl_v4l2_close(&v), 0);
}

int main(void)
{
	RUN(test_seq_layouts);
	RUN(test_names);
	RUN(test_open_errors);
	return pl_test_report();
}

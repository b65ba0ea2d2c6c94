/* Emission orders (port.h): which row is the k-th one sent to the port.
**
** Interlaced orders send one field (every other row) and then the other. With
** height h the even field has (h + 1) / 2 rows and the odd field h / 2, so for
** h = 1 the bottom-field-first order has an empty first field and sends row 0 as
** the only row of its second field.
*/
#include "../core.h"

int32_t pl_order_first_field_rows(pl_order order, int32_t height)
{
	if (height <= 0)
		return 0;
	switch (order) {
	case PL_ORDER_INTERLACED:
		return height / 2 + (height & 1);
	case PL_ORDER_INTERLACED_BOTTOM:
		return height / 2;
	case PL_ORDER_RASTER:
	default:
		return height;
	}
}

int32_t pl_order_row(pl_order order, int32_t height, int32_t k)
{
	int32_t first;

	if (k < 0 || k >= height)
		return -1;
	first = pl_order_first_field_rows(order, height);
	switch (order) {
	case PL_ORDER_INTERLACED:
		return k < first ? 2 * k : 2 * (k - first) + 1;
	case PL_ORDER_INTERLACED_BOTTOM:
		return k < first ? 2 * k + 1 : 2 * (k - first);
	case PL_ORDER_RASTER:
	default:
		return k;
	}
}

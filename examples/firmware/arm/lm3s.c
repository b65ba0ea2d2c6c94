/* lm3s6965evb: board services. No free-running counter is used here (the OLED
** image is the display proof; instruction counts come from the mps2 images and
** the counting plugin), so the counter reads 0. */
#include "fw.h"

const char fw_board[] = "lm3s6965evb";

void fw_counter_init(void) {}
uint64_t fw_counter_read(void) { return 0; }
uint32_t fw_counter_scale(void) { return 0; }

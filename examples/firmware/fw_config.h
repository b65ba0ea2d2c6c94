/* The core as the firmware images build it (CROSS_M3 in the Makefile's firmware
** section passes -include examples/firmware/fw_config.h, before config.h's
** defaults): only what the teapot frames need, so --gc-sections drops the rest.
** The m4 and rv32 images link the full core (every knob on): the same frames,
** byte for byte, prove that leaving features out changes no pixel. */
#ifndef FW_CONFIG_H
#define FW_CONFIG_H

/* rgb565 (the 320x240 frames) and gray4 (the OLED) */
#define PL_WITH_FORMATS ((1u << PL_FMT_RGB565) | (1u << PL_FMT_GRAY4))
/* ordered dithering only */
#define PL_WITH_DIFFUSION 0
/* the teapot is patches only */
#define PL_WITH_PATCH_METHOD_MESHES 0

#endif

/* The core as the firmware images build it (CROSS_M3 in the Makefile's firmware
** section passes -include examples/firmware/fw_config.h, before config.h's
** defaults): only what the teapot frames need, so --gc-sections drops the rest
** and a frame that asks for more gets PL_ERR_UNSUPPORTED (tests/firmware/lean.c).
** The m4 and rv32 images link the full core (every knob on): the same frames,
** byte for byte, prove that leaving features out changes no pixel. */
#ifndef FW_CONFIG_H
#define FW_CONFIG_H

/* rgb565 (the 320x240 frames) and gray4 (the OLED) */
#define PL_WITH_FORMATS ((1u << PL_FMT_RGB565) | (1u << PL_FMT_GRAY4))
/* ordered dithering only */
#define PL_WITH_DIFFUSION 0
/* the teapot is patches only (Watkins and the patch methods) */
#define PL_WITH_MESHES 0
/* the frames use the default lighting, one light: every pl_lighting, pl_shader
** and per-light array (the options, the frame, the shading loops) is sized by
** this, 224 + 280 + ... bytes of stack less than with 8; more lights in a frame
** give PL_ERR_ARG */
#define PL_MAX_LIGHTS 1
/* the default light is directional and the frames cast no shadows: the
** shading that needs a fragment's eye-space position stays out */
#define PL_WITH_POINT_LIGHTS 0
/* no (s, t) per pixel: no aux (s, t), no surface analysis */
#define PL_WITH_ST 0
/* one sample a pixel, opaque materials */
#define PL_WITH_AA 0
#define PL_WITH_TRANSPARENCY 0

/* The Watkins + Gouraud image links a core built with -DFW_GOURAUD_ONLY too
** (build/cross-m3g): no per-pixel (Phong, exact) shading in the polygon methods.
** The other methods' images keep it: patches shade exact by default. */
#ifdef FW_GOURAUD_ONLY
#define PL_WITH_PHONG 0
#else
/* the other images' methods never pack spans straight into the line (only
** Watkins is PL_M_DIRECT): that code stays out of their flash */
#define PL_WITH_DIRECT 0
#endif

#endif

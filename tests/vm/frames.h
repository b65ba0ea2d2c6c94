/* What the VM tests draw, identically in the guest (through a device port) and on
** the host (into the memory port, the reference):
**   "pattern:V"   a synthetic frame (V = variant 0..9): gradients, bars and an
**                 asymmetric marker, sent through the port exactly as pl_render()
**                 sends lines (frame_begin, rows in the port's order, field_end
**                 per field, frame_end); needs only the core's pixel packing.
**   "render:SCENE:METHOD:SHADING:SPIN"  a real pl_render() of tests/data/SCENE.bpt
**                 with the fitted view turned SPIN degrees about the vertical,
**                 METHOD ("" = default) and SHADING (flat, gouraud, phong, exact,
**                 "" = default).
*/
#ifndef VM_FRAMES_H
#define VM_FRAMES_H

#include <stddef.h>
#include <stdint.h>
#include "patchline.h"

/* Sends the frame named by spec through port at w x h (port->format, port->order).
** Returns 0 or the port's / renderer's error; msg gets a reason. */
int vm_frame_send(const char *spec, const pl_port *port, int32_t w, int32_t h,
                  char *msg, size_t msglen);

/* The reference: the same frame rendered into the memory port in format f,
** raster order, `stride` bytes per row. */
int vm_frame_image(const char *spec, pl_format f, int32_t w, int32_t h,
                   uint8_t *out, size_t stride, char *msg, size_t msglen);

/* Where the guest and host find scene files (tests/data in the tree, /plvm/data
** in the VM): set once before rendering, default "tests/data". */
void vm_frames_data_dir(const char *dir);

/* A P6 PPM of 8-bit channels (what plrender -o x.ppm writes): malloc'ed RGB
** rows, or NULL. */
unsigned char *vm_ppm_load(const char *path, int *w, int *h);

/* How many of n rows of img (format f, w pixels, `stride` bytes apart) differ,
** unpacked to 8-bit RGB, from rows first, first + step, ... of the RGB image
** rgb (w pixels wide); -1 without memory. */
long vm_rows_differ(pl_format f, const uint8_t *img, size_t stride, int32_t first, int32_t step,
                    int32_t n, const unsigned char *rgb, int32_t w);

#endif

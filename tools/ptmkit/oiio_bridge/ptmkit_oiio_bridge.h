// SPDX-License-Identifier: Apache-2.0
/* The C ABI between the ptmkit tool and its OpenImageIO bridge module.
 *
 * The tool does not link OpenImageIO (its start-up costs ~0.25 s and 261 shared libraries);
 * it dlopen()s this small module when a command reads or writes .exr/.tif images. Plain C
 * types only, so the module and the tool only have to agree on this header.
 * Every function returns 0 on success, or non-zero with a message in `error`. */
#ifndef PTMKIT_OIIO_BRIDGE_H
#define PTMKIT_OIIO_BRIDGE_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The module is built with hidden visibility; only these functions are exported. */
#define PTMKIT_OIIO_API __attribute__((visibility("default")))

/* Bumped whenever anything below changes; the tool refuses a module with another value. */
#define PTMKIT_OIIO_BRIDGE_ABI 1

/* An interleaved float image, top row first, with named channels and string attributes. */
typedef struct ptmkit_oiio_image {
    int width, height, channels;
    float* pixels;        /* width * height * channels */
    char** channel_names; /* channels entries (may be NULL when writing: OIIO defaults) */
    int attribute_count;
    char** attribute_keys; /* attribute_count entries each */
    char** attribute_values;
} ptmkit_oiio_image;

PTMKIT_OIIO_API int ptmkit_oiio_abi(void);

/* Encodes `image` as 32-bit float in the format named by the extension of `path` (only the name
 * is used: nothing is written). *bytes is malloc'ed; release with ptmkit_oiio_free_bytes. */
PTMKIT_OIIO_API int ptmkit_oiio_encode(const char* path, const ptmkit_oiio_image* image, unsigned char** bytes,
                                       size_t* size, char* error, size_t error_size);

/* Reads a whole image as float (all channels, first subimage). Images over `max_values` floats
 * are refused before anything is allocated. Release with ptmkit_oiio_free_image. */
PTMKIT_OIIO_API int ptmkit_oiio_read(const char* path, size_t max_values, ptmkit_oiio_image* image, char* error,
                                     size_t error_size);

PTMKIT_OIIO_API void ptmkit_oiio_free_image(ptmkit_oiio_image* image);
PTMKIT_OIIO_API void ptmkit_oiio_free_bytes(unsigned char* bytes);

#ifdef __cplusplus
}
#endif

#endif

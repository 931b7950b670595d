/* SPDX-License-Identifier: BSD-3-Clause */
/**
 * @file bf_mavlink.h
 * @brief The mavgen C binding of mavlink_defs/bambi.xml (native/generated/, built by
 *        setup.py / `make gen`, never committed), configured for the receive path.
 *
 * The generated headers trip -Waddress-of-packed-member and -Wconversion, so they
 * are read as system headers: the pragma below covers them whether or not the
 * build also passes `-isystem native/generated`, and the relative include finds
 * them from any build that has native/include on its include path.
 *
 * Configuration (must precede the first mavgen include of a translation unit):
 * no signature check (no key on this side; it would also pull in memcmp and
 * SHA-256), no packing or signing of outgoing frames, no field-info tables.
 * Only the static inline helpers a translation unit calls are emitted, and the
 * receive path calls none that keeps state (no channel globals).
 */
#ifndef BAMBI_BF_MAVLINK_H
#define BAMBI_BF_MAVLINK_H

/* BF_MAVLINK_COVERAGE: set only by the fuzz coverage build (bambi_fw/fuzz/runner.py),
 * because clang maps no source coverage into system headers. */
#ifndef BF_MAVLINK_COVERAGE
#pragma GCC system_header
#endif

#ifndef MAVLINK_NO_SIGNATURE_CHECK
#define MAVLINK_NO_SIGNATURE_CHECK
#endif
#ifndef MAVLINK_NO_SIGN_PACKET
#define MAVLINK_NO_SIGN_PACKET
#endif
#undef MAVLINK_USE_MESSAGE_INFO

#include "../../generated/bambi/mavlink.h"

#endif /* BAMBI_BF_MAVLINK_H */

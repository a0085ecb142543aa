/* The arm side of the r_mini protocol (hardware/PROTOCOL.md §5): mode, latched faults,
 * joint target and the command watchdog. No I/O and no clock: the board passes its
 * microsecond clock (wrapping uint32) and current joint positions in micro-radians, and
 * writes out whatever rmini_arm_next_frame() returns. C99, no malloc, about 300 bytes of RAM.
 *
 * Main loop, once per pass (see hardware/firmware/README.md):
 *     rmini_arm_tick(&arm, now, pos);              // watchdog first
 *     while (bytes available) rmini_arm_receive(&arm, &byte, 1, now, pos);
 *     n = rmini_arm_next_frame(&arm, now, pos, vel, buf, sizeof buf); if (n) write(buf, n);
 *     drive the joints toward arm.target_urad (velocity-limited) */
#ifndef RMINI_ARM_H
#define RMINI_ARM_H

#include <stddef.h>
#include <stdint.h>

#include "rmini_protocol.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    int32_t lower_urad[RMINI_NUM_JOINTS];
    int32_t upper_urad[RMINI_NUM_JOINTS];
    uint32_t watchdog_us;        /* 200000 */
    uint32_t status_interval_us; /* 50000: heartbeat STATUS while no COMMAND arrives */
    uint8_t capabilities;        /* RMINI_CAP_ENCODERLESS if positions are estimates */
    char firmware[9];            /* up to 8 ASCII characters */
} rmini_arm_config_t;

typedef struct {
    rmini_arm_config_t config;
    rmini_stream_t rx;
    uint8_t mode;      /* enum rmini_mode */
    uint16_t faults;   /* RMINI_FAULT_* bits, non-zero exactly in RMINI_MODE_FAULT */
    int32_t target_urad[RMINI_NUM_JOINTS];
    uint16_t ack_seq;
    uint8_t ack_valid;
    uint16_t tx_seq;
    uint32_t last_command_us;
    uint32_t last_status_us;
    uint8_t info_pending;
    uint8_t status_pending;
    uint8_t booted;
} rmini_arm_t;

void rmini_arm_init(rmini_arm_t *arm, const rmini_arm_config_t *config, uint32_t now_us,
                    const int32_t position_urad[RMINI_NUM_JOINTS]);

/* Watchdog check; call on every main-loop pass before rmini_arm_receive. */
void rmini_arm_tick(rmini_arm_t *arm, uint32_t now_us, const int32_t position_urad[RMINI_NUM_JOINTS]);

/* Feeds received bytes and acts on each accepted message; returns how many were accepted. */
int rmini_arm_receive(rmini_arm_t *arm, const uint8_t *data, size_t len, uint32_t now_us,
                      const int32_t position_urad[RMINI_NUM_JOINTS]);

/* Acts on one decoded HELLO or COMMAND (rmini_arm_receive calls it). */
void rmini_arm_handle(rmini_arm_t *arm, const rmini_message_t *msg, uint32_t now_us,
                      const int32_t position_urad[RMINI_NUM_JOINTS]);

/* Board code: an e-stop input or a motor-driver alarm. */
void rmini_arm_latch_hardware_fault(rmini_arm_t *arm, const int32_t position_urad[RMINI_NUM_JOINTS]);

/* Writes the next frame to send (INFO if owed, else STATUS if due) into `out`
 * (RMINI_MAX_WIRE_FRAME + 1 bytes suffice); returns its length, 0 if nothing is due. */
size_t rmini_arm_next_frame(rmini_arm_t *arm, uint32_t now_us,
                            const int32_t position_urad[RMINI_NUM_JOINTS],
                            const int32_t velocity_urad_s[RMINI_NUM_JOINTS], uint8_t *out, size_t cap);

#ifdef __cplusplus
}
#endif

#endif

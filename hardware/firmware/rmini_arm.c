/* The arm-side state machine of the r_mini protocol (PROTOCOL.md §5). */
#include "rmini_arm.h"

#include <string.h>

static void enter(rmini_arm_t *arm, uint8_t mode, const int32_t target[RMINI_NUM_JOINTS]) {
    arm->mode = mode;
    memcpy(arm->target_urad, target, sizeof arm->target_urad);
}

static void latch(rmini_arm_t *arm, uint16_t fault, const int32_t position[RMINI_NUM_JOINTS]) {
    arm->faults = (uint16_t)(arm->faults | fault);
    if (arm->mode != RMINI_MODE_FAULT) {
        enter(arm, RMINI_MODE_FAULT, position);
    }
}

static int inside_limits(const rmini_arm_t *arm, const int32_t position[RMINI_NUM_JOINTS]) {
    int i;
    for (i = 0; i < RMINI_NUM_JOINTS; ++i) {
        if (position[i] < arm->config.lower_urad[i] || position[i] > arm->config.upper_urad[i]) {
            return 0;
        }
    }
    return 1;
}

void rmini_arm_init(rmini_arm_t *arm, const rmini_arm_config_t *config, uint32_t now_us,
                    const int32_t position_urad[RMINI_NUM_JOINTS]) {
    memset(arm, 0, sizeof *arm);
    arm->config = *config;
    arm->config.firmware[8] = '\0';
    rmini_stream_init(&arm->rx, RMINI_ARM_ACCEPTS);
    enter(arm, RMINI_MODE_IDLE, position_urad);
    arm->last_command_us = now_us;
    arm->last_status_us = now_us;
    arm->info_pending = 1;
}

void rmini_arm_tick(rmini_arm_t *arm, uint32_t now_us, const int32_t position_urad[RMINI_NUM_JOINTS]) {
    if ((arm->mode == RMINI_MODE_TRACKING || arm->mode == RMINI_MODE_HOLDING) &&
        (uint32_t)(now_us - arm->last_command_us) >= arm->config.watchdog_us) {
        latch(arm, RMINI_FAULT_WATCHDOG, position_urad);
    }
}

void rmini_arm_handle(rmini_arm_t *arm, const rmini_message_t *msg, uint32_t now_us,
                      const int32_t position_urad[RMINI_NUM_JOINTS]) {
    if (msg->type == RMINI_MSG_HELLO) {
        arm->ack_valid = 0;
        arm->info_pending = 1;
        return;
    }
    if (msg->type != RMINI_MSG_COMMAND) {
        return;
    }
    arm->ack_seq = msg->seq;
    arm->ack_valid = 1;
    arm->last_command_us = now_us;
    arm->status_pending = 1;
    if (msg->u.command.flags & RMINI_CMD_RESET_FAULT) {
        arm->faults = 0;
        enter(arm, RMINI_MODE_HOLDING, position_urad);
    } else if (arm->mode == RMINI_MODE_FAULT) {
        /* acknowledged, not acted on */
    } else if (msg->u.command.flags & RMINI_CMD_HOLD) {
        if (arm->mode != RMINI_MODE_HOLDING) {
            enter(arm, RMINI_MODE_HOLDING, position_urad);
        }
    } else if (inside_limits(arm, msg->u.command.position_urad)) {
        enter(arm, RMINI_MODE_TRACKING, msg->u.command.position_urad);
    } else {
        latch(arm, RMINI_FAULT_LIMIT, position_urad);
    }
}

int rmini_arm_receive(rmini_arm_t *arm, const uint8_t *data, size_t len, uint32_t now_us,
                      const int32_t position_urad[RMINI_NUM_JOINTS]) {
    rmini_message_t msg;
    size_t i;
    int accepted = 0;
    for (i = 0; i < len; ++i) {
        if (rmini_stream_push(&arm->rx, data[i], &msg)) {
            rmini_arm_handle(arm, &msg, now_us, position_urad);
            ++accepted;
        }
    }
    return accepted;
}

void rmini_arm_latch_hardware_fault(rmini_arm_t *arm, const int32_t position_urad[RMINI_NUM_JOINTS]) {
    latch(arm, RMINI_FAULT_HARDWARE, position_urad);
}

size_t rmini_arm_next_frame(rmini_arm_t *arm, uint32_t now_us,
                            const int32_t position_urad[RMINI_NUM_JOINTS],
                            const int32_t velocity_urad_s[RMINI_NUM_JOINTS], uint8_t *out, size_t cap) {
    rmini_message_t msg;
    size_t prefix = 0, n;
    if (!arm->booted) {
        if (cap < 1) {
            return 0;
        }
        arm->booted = 1;
        out[0] = 0; /* lets the host drop any partial frame it holds */
        prefix = 1;
    }
    memset(&msg, 0, sizeof msg);
    msg.time_us = now_us;
    if (arm->info_pending) {
        arm->info_pending = 0;
        msg.type = RMINI_MSG_INFO;
        msg.u.info.protocol_version = RMINI_PROTOCOL_VERSION;
        msg.u.info.num_joints = RMINI_NUM_JOINTS;
        msg.u.info.capabilities = arm->config.capabilities;
        msg.u.info.watchdog_ms = (uint16_t)(arm->config.watchdog_us / 1000u);
        memcpy(msg.u.info.firmware, arm->config.firmware, sizeof msg.u.info.firmware);
    } else if (arm->status_pending ||
               (uint32_t)(now_us - arm->last_status_us) >= arm->config.status_interval_us) {
        arm->status_pending = 0;
        arm->last_status_us = now_us;
        msg.type = RMINI_MSG_STATUS;
        msg.u.status.ack_seq = arm->ack_seq;
        msg.u.status.mode = arm->mode;
        msg.u.status.flags = (uint8_t)((arm->ack_valid ? RMINI_STATUS_ACK_VALID : 0u) |
                                       ((arm->config.capabilities & RMINI_CAP_ENCODERLESS)
                                            ? RMINI_STATUS_ESTIMATED : 0u));
        msg.u.status.faults = arm->faults;
        msg.u.status.rx_rejected = (uint16_t)(rmini_counters_rejected(&arm->rx.counters) & 0xFFFFu);
        memcpy(msg.u.status.position_urad, position_urad, sizeof msg.u.status.position_urad);
        memcpy(msg.u.status.velocity_urad_s, velocity_urad_s, sizeof msg.u.status.velocity_urad_s);
    } else {
        return prefix;
    }
    msg.seq = arm->tx_seq++;
    n = rmini_encode_frame(&msg, out + prefix, cap - prefix);
    return n ? prefix + n : 0;
}

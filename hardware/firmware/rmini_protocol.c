/* r_mini serial protocol v1: encoding, decoding and the counting stream decoder. */
#include "rmini_protocol.h"

#include <math.h>
#include <string.h>

#include "rmini_cobs.h"
#include "rmini_crc16.h"

#define RMINI_INT32_MAX 2147483647L

static void put_u16(uint8_t *p, uint16_t v) {
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)(v >> 8);
}

static void put_u32(uint8_t *p, uint32_t v) {
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)((v >> 8) & 0xFFu);
    p[2] = (uint8_t)((v >> 16) & 0xFFu);
    p[3] = (uint8_t)(v >> 24);
}

static uint16_t get_u16(const uint8_t *p) { return (uint16_t)(p[0] | ((uint16_t)p[1] << 8)); }

static uint32_t get_u32(const uint8_t *p) {
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

/* Two's complement without relying on implementation-defined conversions. */
static void put_i32(uint8_t *p, int32_t v) { put_u32(p, (uint32_t)v); }

static int32_t get_i32(const uint8_t *p) {
    uint32_t u = get_u32(p);
    if (u <= 0x7FFFFFFFu) {
        return (int32_t)u;
    }
    return (int32_t)(-(int32_t)(0xFFFFFFFFu - u) - 1);
}

uint32_t rmini_counters_rejected(const rmini_counters_t *c) {
    return c->oversize + c->cobs_error + c->crc_error + c->bad_length + c->unknown_type +
           c->unexpected_type + c->bad_field + c->duplicate + c->out_of_order;
}

int32_t rmini_to_micro(double value) {
    double scaled;
    if (!isfinite(value)) {
        return 0;
    }
    scaled = value * 1e6;
    if (scaled >= 2147483647.0) {
        return (int32_t)RMINI_INT32_MAX;
    }
    if (scaled <= -2147483647.0) {
        return (int32_t)-RMINI_INT32_MAX;
    }
    return (int32_t)lround(scaled);
}

double rmini_from_micro(int32_t value) { return (double)value / 1e6; }

static size_t payload_length(uint8_t type) {
    switch (type) {
    case RMINI_MSG_HELLO: return RMINI_HELLO_LEN;
    case RMINI_MSG_INFO: return RMINI_INFO_LEN;
    case RMINI_MSG_COMMAND: return RMINI_COMMAND_LEN;
    case RMINI_MSG_STATUS: return RMINI_STATUS_LEN;
    default: return 0;
    }
}

static uint8_t accept_bit(uint8_t type) {
    switch (type) {
    case RMINI_MSG_HELLO: return RMINI_ACCEPT_HELLO;
    case RMINI_MSG_INFO: return RMINI_ACCEPT_INFO;
    case RMINI_MSG_COMMAND: return RMINI_ACCEPT_COMMAND;
    case RMINI_MSG_STATUS: return RMINI_ACCEPT_STATUS;
    default: return 0;
    }
}

size_t rmini_encode_payload(const rmini_message_t *msg, uint8_t *out, size_t cap) {
    size_t len = payload_length(msg->type), i;
    uint8_t *body = out + RMINI_HEADER_SIZE;
    if (len == 0 || cap < len) {
        return 0;
    }
    out[0] = msg->type;
    put_u16(out + 1, msg->seq);
    put_u32(out + 3, msg->time_us);
    switch (msg->type) {
    case RMINI_MSG_HELLO:
        body[0] = msg->u.hello.protocol_version;
        body[1] = msg->u.hello.num_joints;
        break;
    case RMINI_MSG_INFO:
        body[0] = msg->u.info.protocol_version;
        body[1] = msg->u.info.num_joints;
        body[2] = msg->u.info.capabilities;
        body[3] = 0;
        put_u16(body + 4, msg->u.info.watchdog_ms);
        memset(body + 6, 0, 8);
        for (i = 0; i < 8 && msg->u.info.firmware[i] != '\0'; ++i) {
            body[6 + i] = (uint8_t)msg->u.info.firmware[i];
        }
        break;
    case RMINI_MSG_COMMAND:
        body[0] = msg->u.command.flags;
        for (i = 0; i < RMINI_NUM_JOINTS; ++i) {
            put_i32(body + 1 + 4 * i, msg->u.command.position_urad[i]);
        }
        break;
    default: /* RMINI_MSG_STATUS */
        put_u16(body, msg->u.status.ack_seq);
        body[2] = msg->u.status.mode;
        body[3] = msg->u.status.flags;
        put_u16(body + 4, msg->u.status.faults);
        put_u16(body + 6, msg->u.status.rx_rejected);
        for (i = 0; i < RMINI_NUM_JOINTS; ++i) {
            put_i32(body + 8 + 4 * i, msg->u.status.position_urad[i]);
            put_i32(body + 32 + 4 * i, msg->u.status.velocity_urad_s[i]);
        }
        break;
    }
    put_u16(out + len - RMINI_CRC_SIZE, rmini_crc16(out, len - RMINI_CRC_SIZE));
    return len;
}

size_t rmini_encode_frame(const rmini_message_t *msg, uint8_t *out, size_t cap) {
    uint8_t payload[RMINI_MAX_PAYLOAD];
    size_t len = rmini_encode_payload(msg, payload, sizeof payload), encoded;
    if (len == 0 || cap < 1) {
        return 0;
    }
    encoded = rmini_cobs_encode(payload, len, out, cap - 1);
    if (encoded == 0) {
        return 0;
    }
    out[encoded] = 0;
    return encoded + 1;
}

rmini_result_t rmini_decode_payload(const uint8_t *p, size_t len, uint8_t accept_mask,
                                    rmini_message_t *out) {
    const uint8_t *body = p + RMINI_HEADER_SIZE;
    uint8_t type;
    size_t i;
    if (len < RMINI_HEADER_SIZE + RMINI_CRC_SIZE) {
        return RMINI_REJECT_BAD_LENGTH;
    }
    if (get_u16(p + len - RMINI_CRC_SIZE) != rmini_crc16(p, len - RMINI_CRC_SIZE)) {
        return RMINI_REJECT_CRC;
    }
    type = p[0];
    if (payload_length(type) == 0) {
        return RMINI_REJECT_UNKNOWN_TYPE;
    }
    if ((accept_bit(type) & accept_mask) == 0) {
        return RMINI_REJECT_UNEXPECTED_TYPE;
    }
    if (len != payload_length(type)) {
        return RMINI_REJECT_BAD_LENGTH;
    }
    out->type = type;
    out->seq = get_u16(p + 1);
    out->time_us = get_u32(p + 3);
    switch (type) {
    case RMINI_MSG_HELLO:
        out->u.hello.protocol_version = body[0];
        out->u.hello.num_joints = body[1];
        break;
    case RMINI_MSG_INFO:
        out->u.info.protocol_version = body[0];
        out->u.info.num_joints = body[1];
        out->u.info.capabilities = body[2];
        out->u.info.watchdog_ms = get_u16(body + 4);
        for (i = 0; i < 8; ++i) {
            out->u.info.firmware[i] = (char)body[6 + i];
        }
        out->u.info.firmware[8] = '\0';
        break;
    case RMINI_MSG_COMMAND:
        if (body[0] & (uint8_t)~(RMINI_CMD_RESET_FAULT | RMINI_CMD_HOLD)) {
            return RMINI_REJECT_BAD_FIELD;
        }
        out->u.command.flags = body[0];
        for (i = 0; i < RMINI_NUM_JOINTS; ++i) {
            out->u.command.position_urad[i] = get_i32(body + 1 + 4 * i);
        }
        break;
    default: /* RMINI_MSG_STATUS */
        if (body[2] > RMINI_MODE_FAULT) {
            return RMINI_REJECT_BAD_FIELD;
        }
        out->u.status.ack_seq = get_u16(body);
        out->u.status.mode = body[2];
        out->u.status.flags = body[3];
        out->u.status.faults = get_u16(body + 4);
        out->u.status.rx_rejected = get_u16(body + 6);
        for (i = 0; i < RMINI_NUM_JOINTS; ++i) {
            out->u.status.position_urad[i] = get_i32(body + 8 + 4 * i);
            out->u.status.velocity_urad_s[i] = get_i32(body + 32 + 4 * i);
        }
        break;
    }
    return RMINI_OK;
}

void rmini_stream_init(rmini_stream_t *stream, uint8_t accept_mask) {
    memset(stream, 0, sizeof *stream);
    stream->accept_mask = accept_mask;
}

void rmini_stream_reset_sequence(rmini_stream_t *stream) { stream->have_seq = 0; }

static void count(rmini_counters_t *c, rmini_result_t r) {
    switch (r) {
    case RMINI_REJECT_OVERSIZE: ++c->oversize; break;
    case RMINI_REJECT_COBS: ++c->cobs_error; break;
    case RMINI_REJECT_BAD_LENGTH: ++c->bad_length; break;
    case RMINI_REJECT_CRC: ++c->crc_error; break;
    case RMINI_REJECT_UNKNOWN_TYPE: ++c->unknown_type; break;
    case RMINI_REJECT_UNEXPECTED_TYPE: ++c->unexpected_type; break;
    case RMINI_REJECT_BAD_FIELD: ++c->bad_field; break;
    case RMINI_REJECT_DUPLICATE: ++c->duplicate; break;
    case RMINI_REJECT_OUT_OF_ORDER: ++c->out_of_order; break;
    default: ++c->frames_ok; break;
    }
}

static rmini_result_t check_sequence(rmini_stream_t *s, const rmini_message_t *m) {
    uint16_t step;
    if (m->type == RMINI_MSG_HELLO || m->type == RMINI_MSG_INFO || !s->have_seq) {
        s->have_seq = 1;
        s->last_seq = m->seq;
        return RMINI_OK;
    }
    step = (uint16_t)(m->seq - s->last_seq);
    if (step == 0) {
        return RMINI_REJECT_DUPLICATE;
    }
    if (step >= 0x8000u) {
        return RMINI_REJECT_OUT_OF_ORDER;
    }
    s->counters.lost += (uint32_t)(step - 1u);
    s->last_seq = m->seq;
    return RMINI_OK;
}

static int end_of_frame(rmini_stream_t *s, rmini_message_t *out) {
    size_t decoded = 0;
    rmini_result_t r;
    if (s->overflow) {
        s->overflow = 0;
        s->length = 0;
        count(&s->counters, RMINI_REJECT_OVERSIZE);
        return 0;
    }
    if (s->length == 0) {
        ++s->counters.empty;
        return 0;
    }
    if (rmini_cobs_decode(s->buffer, s->length, s->buffer, sizeof s->buffer, &decoded) != 0) {
        s->length = 0;
        count(&s->counters, RMINI_REJECT_COBS);
        return 0;
    }
    s->length = 0;
    r = rmini_decode_payload(s->buffer, decoded, s->accept_mask, out);
    if (r == RMINI_OK) {
        r = check_sequence(s, out);
    }
    count(&s->counters, r);
    return r == RMINI_OK;
}

int rmini_stream_push(rmini_stream_t *s, uint8_t byte, rmini_message_t *out) {
    if (byte == 0) {
        return end_of_frame(s, out);
    }
    if (s->overflow) {
        return 0;
    }
    if (s->length >= RMINI_MAX_ENCODED_FRAME) {
        s->overflow = 1;
        s->length = 0;
        return 0;
    }
    s->buffer[s->length++] = byte;
    return 0;
}

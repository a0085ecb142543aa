/* Host unit tests for the r_mini firmware reference: every vector in test_vectors.h
 * (rendered from hardware/test_vectors.json) byte for byte, plus a seeded corruption fuzz.
 * Build and run:  make -C hardware/firmware test   (the pytest suite does the same with cc).
 * Exit status 0 when every check passes. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rmini_arm.h"
#include "rmini_cobs.h"
#include "rmini_crc16.h"
#include "rmini_protocol.h"
#include "test_vectors.h"

static int checks = 0, failures = 0;

#define CHECK(cond, ...)                                                                \
    do {                                                                                \
        ++checks;                                                                       \
        if (!(cond)) {                                                                  \
            ++failures;                                                                 \
            printf("FAIL %s:%d: ", __FILE__, __LINE__);                                 \
            printf(__VA_ARGS__);                                                        \
            printf("\n");                                                               \
        }                                                                               \
    } while (0)

static int bytes_equal(const uint8_t *a, size_t na, const uint8_t *b, size_t nb) {
    return na == nb && (na == 0 || memcmp(a, b, na) == 0);
}

static int counters_equal(const rmini_counters_t *a, const rmini_counters_t *b) {
    return a->frames_ok == b->frames_ok && a->empty == b->empty && a->oversize == b->oversize &&
           a->cobs_error == b->cobs_error && a->crc_error == b->crc_error &&
           a->bad_length == b->bad_length && a->unknown_type == b->unknown_type &&
           a->unexpected_type == b->unexpected_type && a->bad_field == b->bad_field &&
           a->duplicate == b->duplicate && a->out_of_order == b->out_of_order && a->lost == b->lost;
}

static int messages_equal(const rmini_message_t *a, const rmini_message_t *b) {
    if (a->type != b->type || a->seq != b->seq || a->time_us != b->time_us) {
        return 0;
    }
    switch (a->type) {
    case RMINI_MSG_HELLO:
        return a->u.hello.protocol_version == b->u.hello.protocol_version &&
               a->u.hello.num_joints == b->u.hello.num_joints;
    case RMINI_MSG_INFO:
        return a->u.info.protocol_version == b->u.info.protocol_version &&
               a->u.info.num_joints == b->u.info.num_joints &&
               a->u.info.capabilities == b->u.info.capabilities &&
               a->u.info.watchdog_ms == b->u.info.watchdog_ms &&
               strncmp(a->u.info.firmware, b->u.info.firmware, 8) == 0;
    case RMINI_MSG_COMMAND:
        return a->u.command.flags == b->u.command.flags &&
               memcmp(a->u.command.position_urad, b->u.command.position_urad,
                      sizeof a->u.command.position_urad) == 0;
    default:
        return a->u.status.ack_seq == b->u.status.ack_seq && a->u.status.mode == b->u.status.mode &&
               a->u.status.flags == b->u.status.flags && a->u.status.faults == b->u.status.faults &&
               a->u.status.rx_rejected == b->u.status.rx_rejected &&
               memcmp(a->u.status.position_urad, b->u.status.position_urad,
                      sizeof a->u.status.position_urad) == 0 &&
               memcmp(a->u.status.velocity_urad_s, b->u.status.velocity_urad_s,
                      sizeof a->u.status.velocity_urad_s) == 0;
    }
}

static void test_crc(void) {
    size_t i;
    CHECK(rmini_crc16((const uint8_t *)"123456789", 9) == 0x29B1u, "CRC check value");
    for (i = 0; i < N_CRC_VECTORS; ++i) {
        uint16_t crc = rmini_crc16(crc_vectors[i].input, crc_vectors[i].len);
        CHECK(crc == crc_vectors[i].crc, "crc16 vector %u: got 0x%04x want 0x%04x", (unsigned)i, crc,
              crc_vectors[i].crc);
    }
}

static void test_cobs(void) {
    uint8_t out[512], inplace[512];
    size_t i, n = 0;
    for (i = 0; i < N_COBS_VECTORS; ++i) {
        const struct cobs_vector *v = &cobs_vectors[i];
        size_t encoded = rmini_cobs_encode(v->decoded, v->decoded_len, out, sizeof out);
        CHECK(bytes_equal(out, encoded, v->encoded, v->encoded_len), "cobs encode vector %u", (unsigned)i);
        CHECK(rmini_cobs_decode(v->encoded, v->encoded_len, out, sizeof out, &n) == 0 &&
                  bytes_equal(out, n, v->decoded, v->decoded_len),
              "cobs decode vector %u", (unsigned)i);
        memcpy(inplace, v->encoded, v->encoded_len);
        CHECK(rmini_cobs_decode(inplace, v->encoded_len, inplace, sizeof inplace, &n) == 0 &&
                  bytes_equal(inplace, n, v->decoded, v->decoded_len),
              "cobs in-place decode vector %u", (unsigned)i);
        CHECK(rmini_cobs_encode(v->decoded, v->decoded_len, out, v->encoded_len - 1) == 0,
              "cobs encode refuses a short buffer, vector %u", (unsigned)i);
    }
}

static void test_fixed_point(void) {
    size_t i;
    for (i = 0; i < N_FIXED_POINT_VECTORS; ++i) {
        int32_t micro = rmini_to_micro(fixed_point_vectors[i].value);
        CHECK(micro == fixed_point_vectors[i].micro, "to_micro(%.17g) = %ld, want %ld",
              fixed_point_vectors[i].value, (long)micro, (long)fixed_point_vectors[i].micro);
        CHECK(rmini_from_micro(fixed_point_vectors[i].micro) == (double)fixed_point_vectors[i].micro / 1e6,
              "from_micro(%ld)", (long)fixed_point_vectors[i].micro);
    }
    CHECK(rmini_to_micro(NAN) == 0 && rmini_to_micro(INFINITY) == 0, "non-finite input");
}

static void test_messages(void) {
    uint8_t out[128];
    size_t i, j;
    for (i = 0; i < N_MESSAGE_VECTORS; ++i) {
        const struct message_vector *v = &message_vectors[i];
        rmini_message_t decoded;
        rmini_stream_t stream;
        size_t n = rmini_encode_payload(&v->message, out, sizeof out);
        int got = 0;
        CHECK(bytes_equal(out, n, v->payload, v->payload_len), "%s: payload bytes", v->name);
        n = rmini_encode_frame(&v->message, out, sizeof out);
        CHECK(bytes_equal(out, n, v->frame, v->frame_len), "%s: frame bytes", v->name);
        CHECK(rmini_encode_frame(&v->message, out, v->frame_len - 1) == 0, "%s: short buffer", v->name);
        memset(&decoded, 0, sizeof decoded);
        CHECK(rmini_decode_payload(v->payload, v->payload_len, 0xFF, &decoded) == RMINI_OK &&
                  messages_equal(&decoded, &v->message),
              "%s: decode", v->name);
        rmini_stream_init(&stream, 0xFF);
        for (j = 0; j < v->frame_len; ++j) {
            got += rmini_stream_push(&stream, v->frame[j], &decoded);
        }
        CHECK(got == 1 && messages_equal(&decoded, &v->message), "%s: stream decode", v->name);
    }
}

static void test_rejects(void) {
    size_t i, j;
    for (i = 0; i < N_REJECT_VECTORS; ++i) {
        const struct reject_vector *v = &reject_vectors[i];
        rmini_stream_t stream;
        rmini_message_t msg;
        int accepted = 0;
        rmini_stream_init(&stream, v->accept);
        for (j = 0; j < v->len; ++j) {
            accepted += rmini_stream_push(&stream, v->wire[j], &msg);
        }
        CHECK(accepted == v->accepted, "%s: accepted %d, want %d", v->name, accepted, v->accepted);
        CHECK(counters_equal(&stream.counters, &v->counters), "%s: counters", v->name);
    }
}

static void test_sequence(void) {
    rmini_stream_t stream;
    rmini_message_t msg;
    size_t i, j;
    rmini_stream_init(&stream, RMINI_ARM_ACCEPTS);
    for (i = 0; i < N_SEQUENCE_STEPS; ++i) {
        int accepted = 0;
        for (j = 0; j < sequence_steps[i].len; ++j) {
            accepted += rmini_stream_push(&stream, sequence_steps[i].wire[j], &msg);
        }
        CHECK(accepted == sequence_steps[i].accepted, "sequence step %u: accepted %d", (unsigned)i, accepted);
    }
    CHECK(counters_equal(&stream.counters, &sequence_counters), "sequence counters");
}

static void test_arm_scenario(void) {
    rmini_arm_t arm;
    uint8_t out[RMINI_MAX_WIRE_FRAME + 1];
    size_t i;
    memset(&arm, 0, sizeof arm);
    for (i = 0; i < N_SCENARIO_STEPS; ++i) {
        const struct scenario_step *s = &scenario_steps[i];
        switch (s->op) {
        case OP_INIT: rmini_arm_init(&arm, &scenario_config, s->now_us, s->position_urad); break;
        case OP_TICK: rmini_arm_tick(&arm, s->now_us, s->position_urad); break;
        case OP_RECEIVE: rmini_arm_receive(&arm, s->bytes, s->len, s->now_us, s->position_urad); break;
        case OP_HARDWARE_FAULT: rmini_arm_latch_hardware_fault(&arm, s->position_urad); break;
        case OP_NEXT_FRAME: {
            size_t n = rmini_arm_next_frame(&arm, s->now_us, s->position_urad, s->velocity_urad_s, out,
                                            sizeof out);
            CHECK(bytes_equal(out, n, s->bytes, s->len), "scenario step %u (%s): frame", (unsigned)i, s->note);
            break;
        }
        }
        CHECK(arm.mode == s->mode, "scenario step %u (%s): mode %u, want %u", (unsigned)i, s->note, arm.mode,
              s->mode);
        CHECK(arm.faults == s->faults, "scenario step %u (%s): faults 0x%x, want 0x%x", (unsigned)i, s->note,
              arm.faults, s->faults);
        CHECK(memcmp(arm.target_urad, s->target_urad, sizeof arm.target_urad) == 0,
              "scenario step %u (%s): target", (unsigned)i, s->note);
        CHECK(arm.ack_seq == s->ack_seq && arm.ack_valid == s->ack_valid, "scenario step %u (%s): ack",
              (unsigned)i, s->note);
        CHECK(rmini_counters_rejected(&arm.rx.counters) == s->rx_rejected, "scenario step %u (%s): rejected",
              (unsigned)i, s->note);
    }
}

/* Seeded corruption: flip 1-3 random bits in valid STATUS frames; a frame whose bytes
 * changed must never come out of the decoder, and every frame must be accounted for. */
static uint32_t lcg_state = 12345u;
static uint32_t lcg(void) {
    lcg_state = lcg_state * 1664525u + 1013904223u;
    return lcg_state >> 8;
}

static void test_corruption_fuzz(void) {
    rmini_stream_t stream;
    rmini_message_t msg, decoded;
    uint8_t frame[RMINI_MAX_WIRE_FRAME], original[RMINI_MAX_WIRE_FRAME];
    uint32_t trial, accepted_corrupt = 0, accepted_clean = 0, corrupted = 0;
    int j;
    rmini_stream_init(&stream, RMINI_HOST_ACCEPTS);
    memset(&msg, 0, sizeof msg);
    msg.type = RMINI_MSG_STATUS;
    for (trial = 0; trial < 20000u; ++trial) {
        size_t n, k;
        int flips = 0;
        msg.seq = (uint16_t)trial;
        msg.time_us = lcg();
        msg.u.status.mode = (uint8_t)(lcg() % 4u);
        for (j = 0; j < RMINI_NUM_JOINTS; ++j) {
            msg.u.status.position_urad[j] = (int32_t)(lcg() % 6000000u) - 3000000;
            msg.u.status.velocity_urad_s[j] = (int32_t)(lcg() % 4000000u) - 2000000;
        }
        n = rmini_encode_frame(&msg, frame, sizeof frame);
        memcpy(original, frame, n);
        if (lcg() % 5u == 0u) { /* 20 % of frames get 1-3 bit flips */
            int count = 1 + (int)(lcg() % 3u);
            for (j = 0; j < count; ++j) {
                uint32_t bit = lcg() % (uint32_t)(n * 8u);
                frame[bit / 8u] ^= (uint8_t)(1u << (bit % 8u));
            }
            flips = memcmp(frame, original, n) != 0; /* two flips of one bit cancel */
            corrupted += (uint32_t)flips;
        }
        for (k = 0; k < n; ++k) {
            if (rmini_stream_push(&stream, frame[k], &decoded)) {
                if (flips || !messages_equal(&decoded, &msg)) {
                    ++accepted_corrupt;
                } else {
                    ++accepted_clean;
                }
            }
        }
        if (flips) { /* resynchronise as a real receiver would at the next delimiter */
            rmini_stream_push(&stream, 0, &decoded);
        }
    }
    CHECK(accepted_corrupt == 0, "fuzz: %lu corrupted frames accepted", (unsigned long)accepted_corrupt);
    CHECK(corrupted > 3000u && accepted_clean == 20000u - corrupted,
          "fuzz: %lu clean frames accepted of %lu", (unsigned long)accepted_clean,
          (unsigned long)(20000u - corrupted));
    CHECK(rmini_counters_rejected(&stream.counters) >= corrupted, "fuzz: %lu rejected for %lu corrupted",
          (unsigned long)rmini_counters_rejected(&stream.counters), (unsigned long)corrupted);
}

int main(void) {
    test_crc();
    test_cobs();
    test_fixed_point();
    test_messages();
    test_rejects();
    test_sequence();
    test_arm_scenario();
    test_corruption_fuzz();
    printf("rmini firmware tests: %d checks, %d failures\n", checks, failures);
    return failures == 0 ? 0 : 1;
}

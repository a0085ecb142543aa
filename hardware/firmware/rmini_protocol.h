/* r_mini serial protocol v1 (hardware/PROTOCOL.md): messages, fixed point, frame encoding,
 * and a byte-at-a-time stream decoder that drops and counts every bad frame.
 * Portable C99: no malloc, no board I/O; a stream decoder needs about 190 bytes of RAM. */
#ifndef RMINI_PROTOCOL_H
#define RMINI_PROTOCOL_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define RMINI_PROTOCOL_VERSION 1u
#define RMINI_NUM_JOINTS 6
#define RMINI_MAX_ENCODED_FRAME 128u /* longer frames are dropped (oversize) */
#define RMINI_HEADER_SIZE 7u
#define RMINI_CRC_SIZE 2u
#define RMINI_MAX_PAYLOAD 65u        /* STATUS */
#define RMINI_MAX_WIRE_FRAME 67u     /* COBS(STATUS) + 0x00 */

enum rmini_msg_type {
    RMINI_MSG_HELLO = 0x01,
    RMINI_MSG_INFO = 0x02,
    RMINI_MSG_COMMAND = 0x10,
    RMINI_MSG_STATUS = 0x20
};

/* Payload length (header + body + CRC) per type. */
#define RMINI_HELLO_LEN 11u
#define RMINI_INFO_LEN 23u
#define RMINI_COMMAND_LEN 34u
#define RMINI_STATUS_LEN 65u

/* Which types a receiver accepts. */
#define RMINI_ACCEPT_HELLO 0x01u
#define RMINI_ACCEPT_INFO 0x02u
#define RMINI_ACCEPT_COMMAND 0x04u
#define RMINI_ACCEPT_STATUS 0x08u
#define RMINI_ARM_ACCEPTS (RMINI_ACCEPT_HELLO | RMINI_ACCEPT_COMMAND)
#define RMINI_HOST_ACCEPTS (RMINI_ACCEPT_INFO | RMINI_ACCEPT_STATUS)

/* COMMAND flags */
#define RMINI_CMD_RESET_FAULT 0x01u
#define RMINI_CMD_HOLD 0x02u
/* STATUS flags */
#define RMINI_STATUS_ESTIMATED 0x01u
#define RMINI_STATUS_ACK_VALID 0x02u
/* INFO capabilities */
#define RMINI_CAP_ENCODERLESS 0x01u
/* STATUS faults (latched) */
#define RMINI_FAULT_WATCHDOG 0x0001u
#define RMINI_FAULT_LIMIT 0x0002u
#define RMINI_FAULT_HARDWARE 0x0004u

enum rmini_mode { RMINI_MODE_IDLE = 0, RMINI_MODE_TRACKING = 1, RMINI_MODE_HOLDING = 2, RMINI_MODE_FAULT = 3 };

typedef struct {
    uint8_t protocol_version;
    uint8_t num_joints;
} rmini_hello_t;

typedef struct {
    uint8_t protocol_version;
    uint8_t num_joints;
    uint8_t capabilities;
    uint16_t watchdog_ms;
    char firmware[9]; /* up to 8 ASCII characters, NUL-terminated */
} rmini_info_t;

typedef struct {
    uint8_t flags;
    int32_t position_urad[RMINI_NUM_JOINTS];
} rmini_command_t;

typedef struct {
    uint16_t ack_seq;
    uint8_t mode;
    uint8_t flags;
    uint16_t faults;
    uint16_t rx_rejected;
    int32_t position_urad[RMINI_NUM_JOINTS];
    int32_t velocity_urad_s[RMINI_NUM_JOINTS];
} rmini_status_t;

typedef struct {
    uint8_t type; /* enum rmini_msg_type */
    uint16_t seq;
    uint32_t time_us;
    union {
        rmini_hello_t hello;
        rmini_info_t info;
        rmini_command_t command;
        rmini_status_t status;
    } u;
} rmini_message_t;

/* Why a frame was dropped (the counters below have one field per reason). */
typedef enum {
    RMINI_OK = 0,
    RMINI_REJECT_OVERSIZE,
    RMINI_REJECT_COBS,
    RMINI_REJECT_BAD_LENGTH,
    RMINI_REJECT_CRC,
    RMINI_REJECT_UNKNOWN_TYPE,
    RMINI_REJECT_UNEXPECTED_TYPE,
    RMINI_REJECT_BAD_FIELD,
    RMINI_REJECT_DUPLICATE,
    RMINI_REJECT_OUT_OF_ORDER
} rmini_result_t;

typedef struct {
    uint32_t frames_ok;
    uint32_t empty;
    uint32_t oversize;
    uint32_t cobs_error;
    uint32_t crc_error;
    uint32_t bad_length;
    uint32_t unknown_type;
    uint32_t unexpected_type;
    uint32_t bad_field;
    uint32_t duplicate;
    uint32_t out_of_order;
    uint32_t lost;
} rmini_counters_t;

/* Sum of the rejection counters (everything except frames_ok, empty, lost). */
uint32_t rmini_counters_rejected(const rmini_counters_t *c);

/* Fixed point: radians (or rad/s) <-> int32 micro-units; round half away from zero,
 * saturate at +-INT32_MAX. Exact only where double is 64-bit (not on AVR, where the
 * firmware should stay in integer micro-radians). Non-finite input returns 0. */
int32_t rmini_to_micro(double value);
double rmini_from_micro(int32_t value);

/* Header + body + CRC into `out`; returns the payload length, 0 if `cap` is too small
 * or the type is unknown. */
size_t rmini_encode_payload(const rmini_message_t *msg, uint8_t *out, size_t cap);

/* COBS(payload) + 0x00 into `out` (RMINI_MAX_WIRE_FRAME bytes always suffice);
 * returns the wire length or 0. */
size_t rmini_encode_frame(const rmini_message_t *msg, uint8_t *out, size_t cap);

/* Checks and parses one decoded payload (no sequence check). */
rmini_result_t rmini_decode_payload(const uint8_t *payload, size_t len, uint8_t accept_mask,
                                    rmini_message_t *out);

/* A receiver: feed it bytes one at a time. */
typedef struct {
    uint8_t accept_mask;
    uint8_t buffer[RMINI_MAX_ENCODED_FRAME];
    uint8_t length;
    uint8_t overflow;
    uint8_t have_seq;
    uint16_t last_seq;
    rmini_counters_t counters;
} rmini_stream_t;

void rmini_stream_init(rmini_stream_t *stream, uint8_t accept_mask);

/* Forget the last accepted seq. */
void rmini_stream_reset_sequence(rmini_stream_t *stream);

/* Consumes one byte. Returns 1 and fills *out when it completes an accepted message,
 * 0 otherwise (nothing yet, or a frame dropped and counted). */
int rmini_stream_push(rmini_stream_t *stream, uint8_t byte, rmini_message_t *out);

#ifdef __cplusplus
}
#endif

#endif

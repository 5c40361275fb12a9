"""Cycle costs of the gondola firmware's C, as MPLAB C30 -O1 would compile it for the dsPIC30F.

These are estimates: the thesis's C is not available, so each constant is the instruction
sequence its C statements are assumed to compile to (written beside it), counted with the
dsPIC30F instruction timings (DS70157 programmer's reference): most instructions 1 cycle; taken
branches, CALL and GOTO 2; RETURN and RETFIE 3; PUSH.D/POP.D 2; a 16/16 or 32/16 divide 18
(REPEAT #17 + DIV); MUL 1. Software float (not used here) would be 100-200 cycles per operation.
What is exact is the MCU's part: the interrupt entry (4) and RETFIE (3), which the MCU adds
itself, and every peripheral's timing (docs/mcu.md).

Each routine yields these at the place the work is done, so a higher-priority interrupt splits
them where it would split the real code. tests/firmware_emu/firmware/test_costs.py pins every
one through an effect measured on a run (an ISR's service cycles, the configuration time, the
first packet's latency, the CPU load), each expected figure written out as the sum of these.
"""

# -- ISR frame -----------------------------------------------------------------------------------
#: C30's interrupt prologue: PUSH.D W0..W7 (4 x 2) + PUSH RCOUNT (1); the epilogue mirrors it.
ISR_PROLOGUE = 9
ISR_EPILOGUE = 9
#: A small ISR that uses only W0..W3 saves two register pairs and no RCOUNT.
SMALL_ISR_PROLOGUE = 4
SMALL_ISR_EPILOGUE = 4
CLEAR_FLAG = 1            # BCLR IFSx, #bit
CALL_RETURN = 5           # CALL (2) + RETURN (3)

# -- common operations ----------------------------------------------------------------------------
SFR_WRITE = 2             # MOV #lit, W0 ; MOV W0, SFR
SFR_READ_TEST = 2         # BTSS/BTSC on an SFR bit + the branch
LOOP_ITER = 3             # DEC/compare + BRA NZ (2)
FLETCHER_PER_BYTE = 4     # MOV.B [W1++], W0 ; ADD.B W0, W2, W2 ; ADD.B W2, W3, W3 (+1 ZE)

# -- start-up (main before its loop) ---------------------------------------------------------------
#: crt0 before main: stack and PSV set-up, .bss cleared and .data copied (~1 KiB of RAM, 2 bytes
#: per REPEAT-ed MOV: ~512 cycles, plus ~90 of set-up).
CRT0 = 600
#: Decoding RCON into a reset cause: six BTSC tests and a store.
RESET_CAUSE_DECODE = 16
#: One peripheral's init function (the C30 peripheral-library macros): a call, a few writes.
PERIPHERAL_INIT_CALL = CALL_RETURN
I2C_STEP = 6              # start one I2C master event and poll ACKSTAT after it (blocking driver)

# -- main loop ------------------------------------------------------------------------------------
#: One pass: test the fix flag, BSET/BCLR the LED latch, test the status-LED request, CLRWDT,
#: branch back.
MAIN_LOOP_PASS = 9

# -- T1: the IMU packet ----------------------------------------------------------------------------
T1_TICK_BOOKKEEPING = 6   # tick++ (32-bit), seq++, the just-reset countdown
#: DISI #24 + copy and zero five 32-bit ADC sums and the scan count (2 + 2 cycles each).
T1_ADC_SNAPSHOT = 24
T1_AVERAGE_SHIFT = 4      # one channel: 32-bit sum >> 2 (LSR/RRC pair, twice) -- 4 scans
T1_AVERAGE_DIVIDE = 22    # one channel when the scan count is not 4: 32/16 divide (18) + moves
#: Status byte (six flag tests and BSETs) and the eleven 16-bit fields copied into the struct.
T1_FILL_FIELDS = 40
#: The fix's age (issue 11): (u16)(tick - sol_tick) > max age: SUB, CP, BRA GTU; taken only while
#: fix_ok is set (its test is one of T1_FILL_FIELDS's six).
T1_GPS_FIX_AGE = 3
#: The anemometer-stall bit: test the reference flag and the just-reset count, BSET: 3.
T1_ANEMO_STALL = 3
T1_COUNTERS = 12          # parser error counters summed into cmd_bad / gps_bad
#: Fletcher-8 over SIG0, SIG1 and the 32-byte payload, then CK_A, CK_B, STOP stores.
T1_CHECKSUM = FLETCHER_PER_BYTE * 34 + LOOP_ITER + 6
T1_COMPASS_SCHEDULE = 10  # the tick % N test and, when due, a call that starts a compass job

# -- the downlink ring buffer ---------------------------------------------------------------------
RING_SPACE_CHECK = 8      # free = (tail - head - 1) & mask; compare with the packet length
RING_COPY_PER_BYTE = 5    # MOV.B [W1++], W0 ; MOV.B W0, [W2+W3] ; INC ; AND #mask ; (loop in REPEAT-less C)
RING_COMMIT = 3           # store the new head, BSET IEC0, #U1TXIE
RING_DROP = 4             # count a dropped packet
#: U1TX ISR, per byte: BTSC U1STA, #UTXBF ; head == tail ? ; MOV.B ring[tail], W0 ; MOV W0, U1TXREG ; tail++ & mask ; BRA
U1TX_PER_BYTE = 10
U1TX_EMPTY = 4            # the ring is empty: BCLR IEC0, #U1TXIE
#: The thesis's T1 loop per byte after the UTXBF wait: load, U1TXREG store, index, branch.
BUSY_TX_PER_BYTE = 6

# -- T2 and ADC ------------------------------------------------------------------------------------
T2_START_SCAN = 2         # ADCON1 |= ADON | ASAM (one IOR to the SFR)
#: ADC ISR: five times (MOV ADCBUFn, W0 ; ADD W0, sum_lo ; ADDC #0, sum_hi), the scan count, ADON = 0.
ADC_PER_CHANNEL = 4
ADC_BOOKKEEPING = 4

# -- IC1 and T3: the anemometer ---------------------------------------------------------------------
IC1_CAPTURE = 8           # MOV IC1BUF ; CLR TMR3 ; test the reference flag ; store the period
T3_TIMEOUT = 4            # period = 0 ; reference = 0

# -- U1RX / U2RX: the byte-wise receivers (ubx_receiver.py, command_receiver.py) -------------------
UART_OERR_CHECK = 2       # BTSC UxSTA, #OERR
UART_OERR_HANDLE = 6      # count (saturating) and BCLR UxSTA, #OERR
UART_RX_LOOP = 3          # BTSS UxSTA, #URXDA + BRA back: the ISR's while (UxSTAbits.URXDA)
#: Every byte, whatever the state: MOV UxRXREG, W0 (1); the switch on the state as C30 compiles a
#: dense one, MOV state, W1 ; SUB W1, #n, [W15] ; BRA GTU, default (1 each) ; BRA W1 (2) into the
#: jump table ; BRA case (2) = 7; the case's break, BRA to the loop (2).
RX_BYTE = 1 + 7 + 2
RX_STATE_STORE = 2        # MOV #next, W2 ; MOV W2, state
RX_COMPARE_LITERAL = 3    # MOV #lit, W2 ; CP.B W0, W2 ; BRA cond (not taken 1)
#: The running Fletcher-8 with the byte in WREG: ADD.B ck_a (ck_a += W0) ; MOV.B ck_a, WREG ;
#: ADD.B ck_b (ck_b += W0): 1 cycle each.
FLETCHER_STEP = 3
#: buf[count++] = b: MOV count, W1 ; MOV #buf, W2 ; MOV.B W0, [W2+W1] ; INC count
RX_BUFFER_STORE = 4
#: count == len ?: MOV len, W0 ; CP count ; BRA NZ
RX_COUNT_TEST = 3
# per state of the UBX receiver (its C is in ubx_receiver.py's docstring)
UBX_SYNC1 = RX_BYTE + RX_COMPARE_LITERAL + RX_STATE_STORE                     # 15
UBX_SYNC2 = RX_BYTE + 2 * RX_COMPARE_LITERAL                                    # 16: 0x62, else 0xB5
UBX_CLASS = RX_BYTE + 3 + RX_STATE_STORE       # MOV.B WREG to cls, ck_a, ck_b: 15
UBX_ID = RX_BYTE + 1 + FLETCHER_STEP + RX_STATE_STORE                           # 16
UBX_LEN1 = RX_BYTE + 2 + FLETCHER_STEP + RX_STATE_STORE   # MOV.B + CLR.B of len's high byte: 17
#: the high byte stored (1), the Fletcher step, len > UBX_BUFFER_BYTES ? (MOV len, W1 ; MOV #64,
#: W2 ; CP ; BRA GTU: 4), CLR count (1), len == 0 ? (CP0 ; BRA Z: 2), the next state: 23
UBX_LEN2 = RX_BYTE + 1 + FLETCHER_STEP + 4 + 1 + 2 + RX_STATE_STORE
UBX_PAYLOAD = RX_BYTE + RX_BUFFER_STORE + FLETCHER_STEP + RX_COUNT_TEST         # 20
UBX_CK_A = RX_BYTE + 2 + RX_STATE_STORE        # CP.B ck_a ; BRA NZ: 14
#: CP.B ck_b ; BRA NZ (2), INC frames (1), CLR state (1), then the frame's identity, (class, id,
#: length) against the three NAV messages the firmware keeps: CP.B, BRA per test (~8): 22
UBX_CK_B = RX_BYTE + 2 + 1 + 1 + 8
# per state of the command receiver (its C is in command_receiver.py's docstring)
CMD_HUNT = RX_BYTE + RX_COMPARE_LITERAL + RX_STATE_STORE                      # 15
#: switch (b) over the 4 signatures as C30 compiles a sparse one, a compare chain (3 per case,
#: 2.5 cases on average: 8), len = n (2), ck_a = 0xA5 + b ; ck_b = 0xA5 + ck_a (MOV #0xA5, W1 ;
#: ADD.B ; MOV.B ; ADD.B ; MOV.B: 5), sig = b (1), CLR count (1), the next state: 29
CMD_SIG1 = RX_BYTE + 8 + 2 + 5 + 1 + 1 + RX_STATE_STORE
#: the chain falls through all 4 cases (12), signature_errors++ (1), b == 0xA5 ? (3), state: 28
CMD_SIG1_UNKNOWN = RX_BYTE + 12 + 1 + RX_COMPARE_LITERAL + RX_STATE_STORE
CMD_PAYLOAD = UBX_PAYLOAD                      # the same buffer store, Fletcher step and count test
CMD_CK = UBX_CK_A                              # CK_A or CK_B: compare, branch, next state
#: CP.B #0x0A ; BRA NZ (2), CLR state (1); an accepted packet's range checks come on top
CMD_STOP = RX_BYTE + 2 + 1
#: One field range check at STOP: MOV field, W1 ; MOV #lo, W2 ; CP ; BRA LT ; MOV #hi, W2 ; CP ;
#: BRA GT (a magic's equality is the same length)
CMD_FIELD_CHECK = 7
LINK_PACKET_DISPATCH = 10  # switch on SIG1, the good-packet counter
#: MOTORS: per motor |p| (3), p * stop_counts (MUL, 1) / 1000 (divide, 18), + stop_counts, << 1 (2),
#: the relay pin (BSET/BCLR 1), the PDC store (1) and the applied value (1): ~28; two motors.
MOTOR_APPLY = 2 * 28 + 4
HEARTBEAT_STORE = 4
COMPASS_RESET_REQUEST = 3
UBX_FRAME_STORE = 16      # the few 32-bit fields of a NAV message copied out (2 cycles each)
UBX_SOL_TICK = 1          # NAV-SOL: the tick it came at, for the fix's age (MOV)
#: GPS packet: iTOW test of the three messages, the saturations of velN/E/D (~8 each), the fix
#: type, 30 payload bytes stored (~1 each) and the Fletcher-8 over 32 bytes.
GPS_PACKET_BUILD = 3 * 8 + 20 + 30 + FLETCHER_PER_BYTE * 32 + 6
CRITICAL_SECTION = 4      # raise IPL to T1's level and restore it (MOV SR with the mask, twice)

# -- PWM: the motor-timeout watchdog -------------------------------------------------------------------
PWM_FRAME = 5             # frames_since_command++ ; compare with the limit ; branch
PWM_TIMEOUT_STOP = 8      # both PDC = stop, both relays forward, flag the timeout

# -- MI2C: the compass state machine ----------------------------------------------------------------
#: One MI2C interrupt: switch on the step (jump table ~6), test ACKSTAT or read I2CRCV, start the
#: next master event (one SFR write), step++.
MI2C_STEP = 14
#: T1's test whether the previous compass transaction is still running (CP0, BRA): issue 11.
COMPASS_BUSY_TEST = 2
#: Abandoning a hung I2C transaction: I2CCON = 0, I2CCON = 0x8000, MI2CIF = 0, the failure count.
COMPASS_ABANDON = 8

/* Arduino Mega (ATmega2560, 16 MHz) hardware layer for the pneumatic unit: UART0 with
 * interrupt-driven ring buffers, 1 ms tick on timer 0, 12 valve PWM channels on the 16-bit
 * timers 1/3/4/5, pressure ADC, supply valve, AVR hardware watchdog. Logic lives in board.c. */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/wdt.h>
#include <stdint.h>

#include "board.h"

#ifndef F_CPU
#define F_CPU 16000000UL
#endif
#define BAUD 115200UL
#define RX_SIZE 128u /* powers of two: index masks */
#define TX_SIZE 256u

/* Pressure sensor: ratiometric 0.2..4.7 V for 0..500 kPa (MPX5500-class). In 0.1 kPa:
 * p = (adc/1024 - 0.04) / 0.0018 * 10 = adc * 5.425 - 222.2 */
#define P_SCALE_NUM 5425L
#define P_OFFSET 222222L

static uint8_t reset_cause_saved __attribute__((section(".noinit")));

/* Runs before main: read and clear MCUSR, stop a watchdog left running by a WDT reset. */
void early_init(void) __attribute__((naked, used, section(".init3")));
void early_init(void) {
  reset_cause_saved = MCUSR;
  MCUSR = 0;
  wdt_disable();
}

static volatile uint8_t rx_buf[RX_SIZE];
static volatile uint8_t rx_head, rx_tail;
static volatile uint8_t tx_buf[TX_SIZE];
static volatile uint8_t tx_head, tx_tail;
static volatile uint32_t ms_counter;
static volatile uint16_t tx_dropped;

ISR(USART0_RX_vect) {
  uint8_t c = UDR0;
  uint8_t next = (uint8_t)((rx_head + 1u) & (RX_SIZE - 1u));
  if (next != rx_tail) { /* full: drop; the CRC rejects the damaged frame */
    rx_buf[rx_head] = c;
    rx_head = next;
  }
}

ISR(USART0_UDRE_vect) {
  if (tx_head == tx_tail) {
    UCSR0B &= (uint8_t) ~(1 << UDRIE0);
    return;
  }
  UDR0 = tx_buf[tx_tail];
  tx_tail = (uint8_t)(tx_tail + 1u); /* TX_SIZE == 256: wraps by itself */
}

ISR(TIMER0_COMPA_vect) { ++ms_counter; }

static uint32_t millis(void) {
  uint32_t t;
  uint8_t sreg = SREG;
  cli();
  t = ms_counter;
  SREG = sreg;
  return t;
}

/* Frames are queued whole or not at all, so a full queue never sends a torn frame. */
static void uart_write(void* ctx, const uint8_t* bytes, size_t len) {
  size_t i;
  uint8_t free_bytes = (uint8_t)(tx_tail - tx_head - 1u);
  (void)ctx;
  if (len > free_bytes) {
    ++tx_dropped;
    return;
  }
  for (i = 0; i < len; ++i) {
    tx_buf[tx_head] = bytes[i];
    tx_head = (uint8_t)(tx_head + 1u);
  }
  UCSR0B |= (1 << UDRIE0);
}

static void uart_init(void) {
  const uint16_t ubrr = (uint16_t)((F_CPU / (8UL * BAUD)) - 1UL); /* U2X: 16 -> 2.1 % error */
  UBRR0H = (uint8_t)(ubrr >> 8);
  UBRR0L = (uint8_t)ubrr;
  UCSR0A = (1 << U2X0);
  UCSR0C = (1 << UCSZ01) | (1 << UCSZ00); /* 8N1 */
  UCSR0B = (1 << RXEN0) | (1 << TXEN0) | (1 << RXCIE0);
}

static void tick_init(void) {
  TCCR0A = (1 << WGM01); /* CTC */
  OCR0A = 249;           /* 16 MHz / 64 / 250 = 1 kHz */
  TCCR0B = (1 << CS01) | (1 << CS00);
  TIMSK0 = (1 << OCIE0A);
}

static uint16_t top_for(uint16_t hz) {
  /* Fast PWM mode 14 (TOP = ICRn), prescaler 8: f = F_CPU / (8 (1 + ICR)); 100 Hz -> 19999. */
  return (uint16_t)(F_CPU / 8UL / hz - 1UL);
}

static void pwm_init(uint16_t hz) {
  const uint16_t top = top_for(hz);
  /* COMnA1|COMnB1|COMnC1: non-inverting on all three channels; WGMn1 + WGMn3|WGMn2 = mode 14. */
  const uint8_t a = (1 << COM1A1) | (1 << COM1B1) | (1 << COM1C1) | (1 << WGM11);
  const uint8_t b = (1 << WGM13) | (1 << WGM12) | (1 << CS11);
  TCCR1A = a;
  TCCR1B = b;
  ICR1 = top;
  OCR1A = OCR1B = OCR1C = 0;
  TCCR3A = a;
  TCCR3B = b;
  ICR3 = top;
  OCR3A = OCR3B = OCR3C = 0;
  TCCR4A = a;
  TCCR4B = b;
  ICR4 = top;
  OCR4A = OCR4B = OCR4C = 0;
  TCCR5A = a;
  TCCR5B = b;
  ICR5 = top;
  OCR5A = OCR5B = OCR5C = 0;
  /* OC1A/B/C = PB5/6/7 (D11-13), OC3A/B/C = PE3/4/5 (D5, D2, D3),
   * OC4A/B/C = PH3/4/5 (D6-8), OC5A/B/C = PL3/4/5 (D46, D45, D44). */
  DDRB |= (1 << PB5) | (1 << PB6) | (1 << PB7);
  DDRE |= (1 << PE3) | (1 << PE4) | (1 << PE5);
  DDRH |= (1 << PH3) | (1 << PH4) | (1 << PH5);
  DDRL |= (1 << PL3) | (1 << PL4) | (1 << PL5);
}

static void pwm_set_top(uint16_t hz) {
  const uint16_t top = top_for(hz);
  ICR1 = top;
  ICR3 = top;
  ICR4 = top;
  ICR5 = top;
}

static void pwm_write(const uint16_t* duty) {
  const uint32_t top1 = (uint32_t)ICR1 + 1UL;
  uint16_t ocr[TPU_CHANNELS];
  uint8_t i;
  for (i = 0; i < TPU_CHANNELS; ++i) ocr[i] = (uint16_t)((duty[i] * top1) / TPU_DUTY_FULL);
  OCR1A = ocr[0];
  OCR1B = ocr[1];
  OCR1C = ocr[2];
  OCR3A = ocr[3];
  OCR3B = ocr[4];
  OCR3C = ocr[5];
  OCR4A = ocr[6];
  OCR4B = ocr[7];
  OCR4C = ocr[8];
  OCR5A = ocr[9];
  OCR5B = ocr[10];
  OCR5C = ocr[11];
}

/* Supply valve on PA0 (D22): high = open. */
static void supply_init(void) {
  DDRA |= (1 << PA0);
  PORTA &= (uint8_t) ~(1 << PA0);
}
static void supply_write(uint8_t open) {
  if (open)
    PORTA |= (1 << PA0);
  else
    PORTA &= (uint8_t) ~(1 << PA0);
}

static uint8_t adc_channel;
static void adc_start(uint8_t ch) {
  ADMUX = (1 << REFS0) | (ch & 0x07); /* AVcc reference */
  if (ch & 0x08)
    ADCSRB |= (1 << MUX5);
  else
    ADCSRB &= (uint8_t) ~(1 << MUX5);
  ADCSRA |= (1 << ADSC);
}
static void adc_init(void) {
  ADCSRA = (1 << ADEN) | (1 << ADPS2) | (1 << ADPS1) | (1 << ADPS0); /* 125 kHz */
  adc_channel = 0;
  adc_start(0);
}

/* Round robin, one channel per pass: never waits for a conversion. */
static void adc_poll(tpu_board* b) {
  int32_t p;
  if (ADCSRA & (1 << ADSC)) return;
  p = ((int32_t)ADC * P_SCALE_NUM - P_OFFSET) / 1000L;
  if (p < 0) p = 0;
  b->pressure[adc_channel] = (uint16_t)p;
  adc_channel = (uint8_t)((adc_channel + 1u) % TPU_CHANNELS);
  adc_start(adc_channel);
}

static tpu_board board;

int main(void) {
  uint8_t cause = reset_cause_saved;
  uart_init();
  tick_init();
  supply_init();
  pwm_init(100);
  adc_init();
  sei();
  wdt_enable(WDTO_250MS);
  tpu_board_init(&board, cause, millis(), uart_write, 0);
  for (;;) {
    uint32_t now = millis();
    while (rx_tail != rx_head) {
      uint8_t c = rx_buf[rx_tail];
      rx_tail = (uint8_t)((rx_tail + 1u) & (RX_SIZE - 1u));
      tpu_board_rx_byte(&board, c, now);
    }
    adc_poll(&board);
    tpu_board_poll(&board, now);
    if (board.pwm_changed) {
      pwm_set_top(board.cfg.pwm_hz);
      board.pwm_changed = 0;
    }
    pwm_write(board.channel_duty);
    supply_write(board.supply_open);
    wdt_reset();
  }
}

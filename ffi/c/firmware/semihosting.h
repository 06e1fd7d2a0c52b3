/* Semihosting, as QEMU answers it (startup.c). */
#ifndef SPEECHFACE_FIRMWARE_SEMIHOSTING_H
#define SPEECHFACE_FIRMWARE_SEMIHOSTING_H

/* A semihosting call: operation op with argument block arg. */
int semihost(int op, const void *arg);
/* Writes a NUL-terminated string to the host's standard output. */
void sh_puts(const char *s);
/* Ends the program with an exit status. */
void sh_exit(int status) __attribute__((noreturn));

#endif

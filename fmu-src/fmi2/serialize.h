/* Flat, pointer-free byte streams for FMU states (fmi2GetFMUstate and friends). */
#ifndef SERIALIZE_H
#define SERIALIZE_H

#include <stddef.h>
#include <stdint.h>

typedef struct {
    unsigned char *data;
    size_t size, capacity;
    int failed; /* out of memory: everything after is dropped */
} Writer;

typedef struct {
    const unsigned char *data;
    size_t size, pos;
    int failed; /* read past the end, or a check failed */
} Reader;

void put_bytes(Writer *w, const void *p, size_t n);
void put_double(Writer *w, double x);
/* integers as 8 bytes on every platform (a Windows long has 4) */
void put_int(Writer *w, int64_t x);
void put_doubles(Writer *w, const double *x, size_t n);

void get_bytes(Reader *r, void *p, size_t n);
double get_double(Reader *r);
int64_t get_int(Reader *r);
void get_doubles(Reader *r, double *x, size_t n);

#endif

#include <stdlib.h>
#include <string.h>

#include "fmi2/serialize.h"

void put_bytes(Writer *w, const void *p, size_t n)
{
    if (w->failed) return;
    if (w->size + n > w->capacity) {
        size_t cap = 2 * (w->size + n) + 256;
        unsigned char *d = (unsigned char *)realloc(w->data, cap);
        if (!d) {
            w->failed = 1;
            return;
        }
        w->data = d;
        w->capacity = cap;
    }
    memcpy(w->data + w->size, p, n);
    w->size += n;
}

void put_double(Writer *w, double x) { put_bytes(w, &x, sizeof x); }

void put_int(Writer *w, int64_t x) { put_bytes(w, &x, sizeof x); }

void put_doubles(Writer *w, const double *x, size_t n)
{
    put_int(w, (int64_t)n);
    put_bytes(w, x, n * sizeof(double));
}

void get_bytes(Reader *r, void *p, size_t n)
{
    if (r->failed || r->pos + n > r->size) {
        r->failed = 1;
        memset(p, 0, n);
        return;
    }
    memcpy(p, r->data + r->pos, n);
    r->pos += n;
}

double get_double(Reader *r)
{
    double x;
    get_bytes(r, &x, sizeof x);
    return x;
}

int64_t get_int(Reader *r)
{
    int64_t x;
    get_bytes(r, &x, sizeof x);
    return x;
}

/* reads exactly n values; a stream that holds another count is corrupt */
void get_doubles(Reader *r, double *x, size_t n)
{
    if ((size_t)get_int(r) != n) {
        r->failed = 1;
        memset(x, 0, n * sizeof(double));
        return;
    }
    get_bytes(r, x, n * sizeof(double));
}

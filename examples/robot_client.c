/*
 * robot_client.c: the robot's side of gaitopt's field protocol in one C99 file
 * (POSIX sockets only; no libraries to install on the robot; it compiles as C++ too).
 *
 * It asks the laptop's `gaitopt robot serve` for the next gait, hands the
 * parameters to your walk engine through one function, walk() below, and posts the
 * result; then the next gait, until the run is finished.
 *
 *     cc -std=c99 -O2 -o robot_client robot_client.c
 *     ./robot_client http://192.168.1.10:8000 [TOKEN] [MAX_TRIALS]
 *
 * A request that gets no answer (the laptop's server restarts, the network drops)
 * is sent again until it is answered, for up to RETRY_FOR_S seconds: a result is
 * stored once however often it is sent, since it names its trial and attempt. A
 * result the server no longer wants (HTTP 409: the operator discarded or voided the
 * trial) is dropped with a line saying why. Exit code 0 when the run is finished or
 * MAX_TRIALS are walked, 2 for a refusal that retrying cannot fix (HTTP 400, 401).
 */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <netdb.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <time.h>
#include <unistd.h>

#define MAX_PARAMS 64
#define MAX_NAME 64
#define MAX_ANSWER (1 << 20)
#define RETRY_FOR_S 600

struct gait {
    int trial, attempt;
    double d_exp_m;
    int n;
    char name[MAX_PARAMS][MAX_NAME];
    double value[MAX_PARAMS];
};

struct result {
    double distance_m, time_s;
    int fell;
    char discard[256]; /* non-empty: discard the trial with this reason */
};

/* ---- REPLACE THIS FUNCTION: send the gait to your walk engine, walk, measure. ----
 * g->name[i], g->value[i]: every parameter of the run, in its unit, inside its
 * range; walk g->d_exp_m metres. Fill r (distance at most d_exp_m), or set
 * r->discard to a reason to walk the trial again. Return 0, or -1 to stop. This
 * one prints the gait and reads "DISTANCE TIME [fell]" or "discard WHY" from stdin. */
static int walk(const struct gait *g, struct result *r)
{
    char line[512];
    printf("walk %.17g m with", g->d_exp_m);
    for (int i = 0; i < g->n; i++)
        printf(" %s=%.17g", g->name[i], g->value[i]);
    printf("\ndistance_m time_s [fell], or 'discard WHY': \n");
    fflush(stdout);
    if (!fgets(line, sizeof line, stdin))
        return -1;
    line[strcspn(line, "\r\n")] = '\0';
    if (strncmp(line, "discard", 7) == 0) {
        const char *why = line[7] ? line + 8 : "discarded";
        snprintf(r->discard, sizeof r->discard, "%.255s", *why ? why : "discarded");
        return 0;
    }
    if (sscanf(line, "%lf %lf", &r->distance_m, &r->time_s) != 2)
        return -1;
    r->fell = strstr(line, "fell") != NULL;
    return 0;
}
/* ---------------------------------------------------------------------------------- */

static char host[256], port[16];
static const char *token = NULL;

static int parse_server(const char *url)
{
    const char *p = strncmp(url, "http://", 7) == 0 ? url + 7 : NULL;
    const char *colon = p ? strrchr(p, ':') : NULL;
    size_t n;
    if (!p || !colon || colon == p)
        return -1;
    n = (size_t)(colon - p);
    if (n >= sizeof host)
        return -1;
    memcpy(host, p, n);
    host[n] = '\0';
    snprintf(port, sizeof port, "%.*s", (int)strcspn(colon + 1, "/"), colon + 1);
    return 0;
}

/* One HTTP/1.1 exchange. Returns the status code (and the body in `answer`), or -1
 * when no complete answer came (the caller sends it again). */
static int exchange(const char *method, const char *path, const char *body, char *answer)
{
    struct addrinfo hints, *ai = NULL;
    char head[1024];
    size_t got = 0;
    ssize_t k;
    int fd = -1, status = -1;
    char *start;
    memset(&hints, 0, sizeof hints);
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    if (getaddrinfo(host, port, &hints, &ai) != 0)
        return -1;
    fd = socket(ai->ai_family, ai->ai_socktype, ai->ai_protocol);
    if (fd < 0 || connect(fd, ai->ai_addr, ai->ai_addrlen) != 0)
        goto done;
    snprintf(head, sizeof head,
             "%s %s HTTP/1.1\r\nHost: %s:%s\r\nConnection: close\r\n"
             "Content-Type: application/json\r\nContent-Length: %zu\r\n%s%s%s\r\n",
             method, path, host, port, body ? strlen(body) : (size_t)0,
             token ? "Authorization: Bearer " : "", token ? token : "", token ? "\r\n" : "");
    if (write(fd, head, strlen(head)) < 0 || (body && write(fd, body, strlen(body)) < 0))
        goto done;
    while (got < MAX_ANSWER - 1 && (k = read(fd, answer + got, MAX_ANSWER - 1 - got)) > 0)
        got += (size_t)k;
    answer[got] = '\0';
    start = strstr(answer, "\r\n\r\n");
    if (!start || sscanf(answer, "HTTP/1.%*d %d", &status) != 1) {
        status = -1;
        goto done;
    }
    memmove(answer, start + 4, strlen(start + 4) + 1);
done:
    if (fd >= 0)
        close(fd);
    freeaddrinfo(ai);
    return status;
}

/* exchange() again and again until an answer other than 502-504 comes. */
static int exchange_until_answered(const char *method, const char *path, const char *body,
                                   char *answer)
{
    time_t deadline = time(NULL) + RETRY_FOR_S;
    struct timespec pause = {0, 200000000L};
    for (;;) {
        int status = exchange(method, path, body, answer);
        if (status > 0 && (status < 502 || status > 504))
            return status;
        if (time(NULL) >= deadline)
            return -1;
        fprintf(stderr, "robot_client: no answer from %s:%s; trying again\n", host, port);
        nanosleep(&pause, NULL);
        if (pause.tv_nsec < 800000000L)
            pause.tv_nsec *= 2;
    }
}

/* The number after "key": in json, from `from` on; NAN-free: 0 if missing. */
static const char *after_key(const char *json, const char *key)
{
    char pattern[MAX_NAME + 4];
    const char *p;
    snprintf(pattern, sizeof pattern, "\"%s\":", key);
    p = strstr(json, pattern);
    if (!p)
        return NULL;
    p += strlen(pattern);
    while (*p == ' ')
        p++;
    return p;
}

static int parse_gait(const char *json, struct gait *g)
{
    const char *request = after_key(json, "request"), *p, *end;
    if (!request)
        return -1;
    if (!(p = after_key(request, "trial")) || sscanf(p, "%d", &g->trial) != 1)
        return -1;
    if (!(p = after_key(request, "attempt")) || sscanf(p, "%d", &g->attempt) != 1)
        return -1;
    if (!(p = after_key(request, "d_exp_m")) || sscanf(p, "%lf", &g->d_exp_m) != 1)
        return -1;
    if (!(p = after_key(request, "params")) || *p != '{')
        return -1;
    end = strchr(p, '}');
    g->n = 0;
    p++;
    while (p && p < end && g->n < MAX_PARAMS) {
        const char *q = strchr(p, '"'), *close = q ? strchr(q + 1, '"') : NULL;
        size_t n;
        if (!q || !close || close > end)
            break;
        n = (size_t)(close - q - 1);
        if (n >= MAX_NAME)
            return -1;
        memcpy(g->name[g->n], q + 1, n);
        g->name[g->n][n] = '\0';
        if (sscanf(close + 1, " : %lf", &g->value[g->n]) != 1)
            return -1;
        g->n++;
        p = strchr(close + 1, ',');
    }
    return 0;
}

static void error_message(const char *answer, char *out, size_t size)
{
    const char *p = after_key(answer, "error");
    size_t n = 0;
    if (p && *p == '"') {
        for (p++; *p && *p != '"' && n + 1 < size; p++)
            out[n++] = *p == '\\' && p[1] ? *++p : *p;
    }
    out[n] = '\0';
}

int main(int argc, char **argv)
{
    static char answer[MAX_ANSWER];
    char body[1024], message[512];
    int max_trials = argc > 3 ? atoi(argv[3]) : -1, recorded = 0;
    if (argc < 2 || parse_server(argv[1]) != 0) {
        fprintf(stderr, "usage: %s http://HOST:PORT [TOKEN] [MAX_TRIALS]\n", argv[0]);
        return 2;
    }
    token = argc > 2 && argv[2][0] ? argv[2] : NULL;
    while (max_trials < 0 || recorded < max_trials) {
        struct gait g;
        struct result r;
        int status = exchange_until_answered("GET", "/api/next", NULL, answer);
        if (status != 200) {
            error_message(answer, message, sizeof message);
            fprintf(stderr, "robot_client: error: GET /api/next: HTTP %d %s\n", status, message);
            return 2;
        }
        if (strstr(answer, "\"finished\":true")) {
            printf("run is finished\n");
            break;
        }
        memset(&r, 0, sizeof r);
        if (parse_gait(answer, &g) != 0) {
            fprintf(stderr, "robot_client: error: cannot read the gait in %.200s\n", answer);
            return 2;
        }
        if (walk(&g, &r) != 0) {
            fprintf(stderr, "robot_client: stopped; trial %d is asked for again\n", g.trial);
            return 130;
        }
        if (r.discard[0]) {
            for (char *c = r.discard; *c; c++)
                if (*c == '"' || *c == '\\' || (unsigned char)*c < 0x20)
                    *c = ' ';
            snprintf(body, sizeof body,
                     "{\"trial\":%d,\"attempt\":%d,\"why\":\"%s\",\"worker\":\"robot_client_c\"}",
                     g.trial, g.attempt, r.discard);
            status = exchange_until_answered("POST", "/api/discard", body, answer);
        } else {
            snprintf(body, sizeof body,
                     "{\"trial\":%d,\"attempt\":%d,\"distance_m\":%.17g,\"time_s\":%.17g,"
                     "\"fell\":%s,\"worker\":\"robot_client_c\"}",
                     g.trial, g.attempt, r.distance_m, r.time_s, r.fell ? "true" : "false");
            status = exchange_until_answered("POST", "/api/record", body, answer);
        }
        error_message(answer, message, sizeof message);
        if (status == 409) {
            printf("trial %d: result not taken (%s)\n", g.trial, message);
            continue;
        }
        if (status != 200) {
            fprintf(stderr, "robot_client: error: trial %d: HTTP %d %s\n", g.trial, status,
                    message);
            return 2;
        }
        if (r.discard[0]) {
            printf("trial %d discarded: %s\n", g.trial, r.discard);
        } else {
            printf("trial %d recorded%s\n", g.trial,
                   strstr(answer, "\"duplicate\":true") ? " (sent again: stored once)" : "");
            recorded++;
        }
        fflush(stdout);
    }
    printf("%d trials recorded\n", recorded);
    return 0;
}

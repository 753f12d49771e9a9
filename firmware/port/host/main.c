/* boretrace-fw-sim: the unchanged controller core on the virtual board, with the PC and
 * module links on pseudo-terminals, EEPROMs in files, a virtual clock and a control
 * channel for tests. See docs/firmware.md ("Host simulator"). */
#define _XOPEN_SOURCE 700
#define _DEFAULT_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "board.h"
#include "bt/device.h"
#include "bt/rtd.h"

#define EXIT_POWER_CUT 3

typedef struct {
    int master, slave;
    char name[128];
} pty;

typedef struct {
    xmem_sim *sim;
    int fd;
    bt_xmem port;
} file_mem;

static board brd;
static bt_device dev;
static file_mem records_file, settings_file;
static double speed = 1.0;

static void die(const char *what)
{
    fprintf(stderr, "boretrace-fw-sim: %s: %s\n", what, strerror(errno));
    exit(2);
}

static void open_pty(pty *p, const char *link)
{
    p->master = posix_openpt(O_RDWR | O_NOCTTY);
    if (p->master < 0 || grantpt(p->master) != 0 || unlockpt(p->master) != 0) {
        die("posix_openpt");
    }
    const char *name = ptsname(p->master);
    if (name == NULL) {
        die("ptsname");
    }
    snprintf(p->name, sizeof p->name, "%s", name);
    p->slave = open(p->name, O_RDWR | O_NOCTTY); /* held open: the master never sees EOF */
    struct termios tio;
    if (p->slave < 0 || tcgetattr(p->slave, &tio) != 0) {
        die("open pty slave");
    }
    cfmakeraw(&tio);
    tcsetattr(p->slave, TCSANOW, &tio);
    fcntl(p->master, F_SETFL, fcntl(p->master, F_GETFL) | O_NONBLOCK);
    if (link != NULL) {
        unlink(link);
        if (symlink(p->name, link) != 0) {
            die("symlink");
        }
    }
}

/* ---- EEPROMs persisted in files: every page write goes to the file at once ---- */

static int file_read(void *ctx, uint32_t addr, uint8_t *buf, size_t len)
{
    file_mem *f = ctx;
    return f->sim->port.read(f->sim, addr, buf, len);
}

static int file_write(void *ctx, uint32_t addr, const uint8_t *buf, size_t len)
{
    file_mem *f = ctx;
    int rc = f->sim->port.write(f->sim, addr, buf, len);
    uint32_t page = addr - addr % f->sim->page_size;
    if (f->fd >= 0 &&
        pwrite(f->fd, f->sim->data + page, f->sim->page_size, page) != (ssize_t)f->sim->page_size) {
        die("write state file");
    }
    if (f->sim->dead) {
        if (f->fd >= 0) {
            fsync(f->fd);
        }
        fprintf(stdout, "power-cut during a memory write\n");
        fflush(stdout);
        _exit(EXIT_POWER_CUT);
    }
    return rc;
}

static void attach_file(file_mem *f, xmem_sim *sim, const char *dir, const char *name)
{
    f->sim = sim;
    f->fd = -1;
    f->port = (bt_xmem){.ctx = f, .read = file_read, .write = file_write, .size = sim->size,
                       .page_size = sim->page_size};
    if (dir == NULL) {
        return;
    }
    char path[512];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    f->fd = open(path, O_RDWR | O_CREAT, 0644);
    if (f->fd < 0) {
        die(path);
    }
    struct stat st;
    if (fstat(f->fd, &st) == 0 && st.st_size == (off_t)sim->size) {
        if (pread(f->fd, sim->data, sim->size, 0) != (ssize_t)sim->size) {
            die("read state file");
        }
    } else if (pwrite(f->fd, sim->data, sim->size, 0) != (ssize_t)sim->size) {
        die("create state file");
    }
}

/* ---- control channel: one text command per line, one "ok ..." or "error ..." back --- */

static void reply_line(int fd, const char *text)
{
    char line[256];
    int n = snprintf(line, sizeof line, "%s\n", text);
    if (write(fd, line, (size_t)n) < 0 && errno != EAGAIN) {
        die("control write");
    }
}

static void control_command(int fd, char *cmd)
{
    char out[200];
    double value = 0.0;
    char word[32] = "";
    int have = sscanf(cmd, "%31s %lf", word, &value);
    if (have < 1) {
        return;
    }
    if (strcmp(word, "time") == 0) {
        bool valid;
        uint32_t t = brd.hal.rtc_get(&brd, &valid);
        snprintf(out, sizeof out, "ok %u %s", t, valid ? "set" : "lost");
    } else if (strcmp(word, "advance") == 0 && have == 2 && value >= 0) {
        board_advance(&brd, (uint64_t)(value * 1000.0));
        snprintf(out, sizeof out, "ok");
    } else if (strcmp(word, "cut") == 0) {
        reply_line(fd, "ok power-cut");
        usleep(100000); /* let the reply reach the reader before the link goes down */
        _exit(EXIT_POWER_CUT);
    } else if (strcmp(word, "damage") == 0 && have == 2 && value >= 0 &&
               (uint32_t)value < dev.log.count &&
               dev.log.slot_of[(uint32_t)value] != BT_LOG_NO_SLOT) {
        /* destroy both copies of record K (past the epoch field), as a failing part would */
        uint32_t slot = dev.log.slot_of[(uint32_t)value];
        for (uint32_t copy = 0; copy < 2; copy++) {
            uint32_t a = copy * (brd.records.size / 2u) + brd.records.page_size +
                         slot * BT_RECORD_SIZE;
            brd.records.data[a + 20u + copy] ^= 0x5Au;
            uint32_t page = a - a % brd.records.page_size;
            if (records_file.fd >= 0 &&
                pwrite(records_file.fd, brd.records.data + page, brd.records.page_size, page) !=
                    (ssize_t)brd.records.page_size) {
                die("write state file");
            }
        }
        snprintf(out, sizeof out, "ok");
    } else if (strcmp(word, "cut-after") == 0 && have == 2 && value >= 1) {
        xmem_sim_cut_after(&brd.records, (uint32_t)value);
        xmem_sim_cut_after(&brd.settings, (uint32_t)value);
        snprintf(out, sizeof out, "ok");
    } else if (strcmp(word, "speed") == 0 && have == 2 && value > 0.0) {
        speed = value;
        snprintf(out, sizeof out, "ok");
    } else if (strcmp(word, "battery") == 0 && have == 2) {
        brd.battery_mv = (uint16_t)value;
        snprintf(out, sizeof out, "ok");
    } else if (strcmp(word, "borehole") == 0 && have == 2) {
        brd.rtd.rtd_ohm = bt_rtd_resistance(100.0, value);
        snprintf(out, sizeof out, "ok");
    } else if (strcmp(word, "rtd-fault") == 0 && have == 2) {
        brd.rtd.inject = (uint8_t)value;
        snprintf(out, sizeof out, "ok");
    } else if (strcmp(word, "module-silent") == 0 && have == 2) {
        brd.stub_silent = value != 0.0;
        snprintf(out, sizeof out, "ok");
    } else if (strcmp(word, "status") == 0) {
        snprintf(out, sizeof out, "ok state=%u records=%u module=%s phase=%u", bt_device_state(&dev),
                 dev.log.count, brd.module_powered ? "on" : "off", (unsigned)dev.phase);
    } else if (strcmp(word, "quit") == 0) {
        reply_line(fd, "ok bye");
        exit(0);
    } else {
        snprintf(out, sizeof out, "error unknown command: %s", word);
    }
    reply_line(fd, out);
}

static void serve_control(pty *p, char *line, size_t *len)
{
    char c;
    while (read(p->master, &c, 1) == 1) {
        if (c == '\n' || c == '\r') {
            line[*len] = 0;
            if (*len > 0) {
                control_command(p->master, line);
            }
            *len = 0;
        } else if (*len < 255) {
            line[(*len)++] = c;
        }
    }
}

static void pump_in(pty *p, board_queue *q)
{
    uint8_t buf[512];
    ssize_t n;
    while (q->len + sizeof buf <= BOARD_QUEUE && (n = read(p->master, buf, sizeof buf)) > 0) {
        board_queue_put(q, buf, (size_t)n);
    }
}

static void pump_out(pty *p, board_queue *q)
{
    uint8_t buf[512];
    size_t n;
    while ((n = board_queue_get(q, buf, sizeof buf)) > 0) {
        size_t done = 0;
        for (int tries = 0; done < n && tries < 1000; tries++) {
            ssize_t w = write(p->master, buf + done, n - done);
            if (w > 0) {
                done += (size_t)w;
            } else {
                usleep(1000);
            }
        }
    }
}

static uint64_t real_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000u + (uint64_t)ts.tv_nsec / 1000000u;
}

static const char *arg_value(int argc, char **argv, const char *name)
{
    for (int i = 1; i + 1 < argc; i++) {
        if (strcmp(argv[i], name) == 0) {
            return argv[i + 1];
        }
    }
    return NULL;
}

static bool arg_flag(int argc, char **argv, const char *name)
{
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], name) == 0) {
            return true;
        }
    }
    return false;
}

static void usage(void)
{
    puts("usage: boretrace-fw-sim [--state DIR] [--link-pc PATH] [--link-module PATH]\n"
         "         [--link-control PATH] [--speed X] [--jump] [--external-module]\n"
         "         [--start-time UNIX_S] [--rtc-backup] [--reset-cause power|brownout|watchdog]\n"
         "         [--serial N]\n"
         "Runs the controller firmware core on a virtual board. Prints the pseudo-terminal\n"
         "names (pc, module, control), then 'ready'. Exit 3 means a simulated power cut.");
}

int main(int argc, char **argv)
{
    if (arg_flag(argc, argv, "--help") || arg_flag(argc, argv, "-h")) {
        usage();
        return 0;
    }
    const char *state = arg_value(argc, argv, "--state");
    const char *v;
    uint64_t start_ms = (uint64_t)time(NULL) * 1000u;
    if ((v = arg_value(argc, argv, "--start-time")) != NULL) {
        start_ms = (uint64_t)strtoull(v, NULL, 10) * 1000u;
    }
    if ((v = arg_value(argc, argv, "--speed")) != NULL) {
        speed = strtod(v, NULL);
        if (!(speed > 0.0)) {
            fprintf(stderr, "boretrace-fw-sim: --speed must be positive\n");
            return 2;
        }
    }
    board_init(&brd, start_ms, 12345u);
    brd.jump_when_idle = arg_flag(argc, argv, "--jump");
    brd.stub_module = !arg_flag(argc, argv, "--external-module");
    brd.rtd.rtd_ohm = bt_rtd_resistance(100.0, 25.0);
    if (state != NULL) {
        mkdir(state, 0755);
    }
    attach_file(&records_file, &brd.records, state, "records.eeprom");
    attach_file(&settings_file, &brd.settings, state, "settings.eeprom");
    brd.hal.records = &records_file.port;
    brd.hal.settings = &settings_file.port;
    if (arg_flag(argc, argv, "--rtc-backup")) {
        brd.rtc_valid = true;
    }
    if ((v = arg_value(argc, argv, "--reset-cause")) != NULL) {
        brd.reset_cause = strcmp(v, "brownout") == 0   ? BT_RESET_BROWN_OUT
                          : strcmp(v, "watchdog") == 0 ? BT_RESET_WATCHDOG
                                                       : BT_RESET_POWER_ON;
    }
    pty pc, module, control;
    open_pty(&pc, arg_value(argc, argv, "--link-pc"));
    open_pty(&module, arg_value(argc, argv, "--link-module"));
    open_pty(&control, arg_value(argc, argv, "--link-control"));
    bt_device_init(&dev, &brd.hal);
    if ((v = arg_value(argc, argv, "--serial")) != NULL && dev.settings.serial == 0) {
        dev.settings.serial = (uint32_t)strtoul(v, NULL, 10);
        (void)bt_settings_save(&dev.store, &dev.settings);
    }
    printf("pc %s\nmodule %s\ncontrol %s\nready\n", pc.name, module.name, control.name);
    fflush(stdout);

    char line[256];
    size_t line_len = 0;
    uint64_t last = real_ms();
    double carry = 0.0;
    bool busy = false;
    for (;;) {
        struct pollfd fds[3] = {{pc.master, POLLIN, 0}, {module.master, POLLIN, 0},
                                {control.master, POLLIN, 0}};
        (void)poll(fds, 3, busy ? 0 : 5); /* after a clock jump there may be more to do */
        uint64_t now = real_ms();
        carry += (double)(now - last) * speed;
        last = now;
        if (carry >= 1.0) {
            board_advance(&brd, (uint64_t)carry);
            carry -= floor(carry);
        }
        serve_control(&control, line, &line_len);
        pump_in(&pc, &brd.pc_in);
        if (!brd.stub_module) {
            pump_in(&module, &brd.module_in);
        }
        uint64_t before = brd.now_ms;
        bt_device_step(&dev);
        busy = brd.now_ms - before > 1000u; /* the step jumped the virtual clock */
        pump_out(&pc, &brd.pc_out);
        if (!brd.stub_module) {
            pump_out(&module, &brd.module_out);
        } else {
            /* the stub module consumes module_out inside the board */
        }
    }
}

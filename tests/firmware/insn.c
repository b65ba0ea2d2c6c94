/* A QEMU TCG plugin that counts executed guest instructions, exactly.
**
**   qemu-system-arm ... -plugin ./libinsn.so,mark=0x1f4,out=insn.txt[,prof=prof.txt]
**
** Every translated instruction gets an inline "add 1" to one 64-bit counter, run
** each time the instruction executes (not per translation block, so a block left
** early by an exception is not over-counted). If mark=ADDR is given, each time
** the instruction at ADDR executes the current count is recorded: the firmware
** calls an empty function fw_mark() before and after each frame, so the
** difference of two marks is the instructions of one frame (plus the few of the
** call itself). At exit the plugin writes "total N" and one "mark N" line per
** recorded mark to out=FILE (default: QEMU's plugin log, -d plugin).
** With prof=FILE it also counts how often each translation block runs and writes
** "vaddr instructions executions" per block to FILE (tests/firmware/profile.sh
** turns that into instructions per function). Instructions, not cycles: QEMU
** has no timing model.
**
** Debian ships no qemu-plugin.h, so the few declarations used are written out
** below from QEMU's public plugin API (API version 1, as in QEMU 7.2).
*/
#include <inttypes.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- the part of QEMU's plugin API (version 1) this plugin uses ---- */
typedef uint64_t qemu_plugin_id_t;
typedef struct qemu_info_t qemu_info_t;          /* only passed through */
struct qemu_plugin_tb;
struct qemu_plugin_insn;
enum qemu_plugin_cb_flags { QEMU_PLUGIN_CB_NO_REGS = 0 };
enum qemu_plugin_op { QEMU_PLUGIN_INLINE_ADD_U64 = 0 };
typedef void (*qemu_plugin_udata_cb_t)(qemu_plugin_id_t id, void *userdata);
typedef void (*qemu_plugin_vcpu_udata_cb_t)(unsigned int vcpu_index, void *userdata);
typedef void (*qemu_plugin_vcpu_tb_trans_cb_t)(qemu_plugin_id_t id, struct qemu_plugin_tb *tb);
void qemu_plugin_register_vcpu_tb_trans_cb(qemu_plugin_id_t id, qemu_plugin_vcpu_tb_trans_cb_t cb);
size_t qemu_plugin_tb_n_insns(const struct qemu_plugin_tb *tb);
struct qemu_plugin_insn *qemu_plugin_tb_get_insn(const struct qemu_plugin_tb *tb, size_t idx);
uint64_t qemu_plugin_insn_vaddr(const struct qemu_plugin_insn *insn);
void qemu_plugin_register_vcpu_insn_exec_inline(struct qemu_plugin_insn *insn,
                                                enum qemu_plugin_op op, void *ptr, uint64_t imm);
void qemu_plugin_register_vcpu_insn_exec_cb(struct qemu_plugin_insn *insn,
                                            qemu_plugin_vcpu_udata_cb_t cb,
                                            enum qemu_plugin_cb_flags flags, void *userdata);
uint64_t qemu_plugin_tb_vaddr(const struct qemu_plugin_tb *tb);
void qemu_plugin_register_vcpu_tb_exec_inline(struct qemu_plugin_tb *tb, enum qemu_plugin_op op,
                                              void *ptr, uint64_t imm);
void qemu_plugin_register_atexit_cb(qemu_plugin_id_t id, qemu_plugin_udata_cb_t cb, void *userdata);
void qemu_plugin_outs(const char *string);

#define EXPORT __attribute__((visibility("default")))
EXPORT extern int qemu_plugin_version;
EXPORT int qemu_plugin_version = 1;
EXPORT int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info, int argc, char **argv);

/* ---- the counter ---- */
#define MAX_MARKS 4096

static uint64_t count;              /* executed instructions (one vCPU) */
static uint64_t mark_addr;
static int have_mark;
static uint64_t marks[MAX_MARKS];
static unsigned nmarks, lost_marks;
static const char *out_path, *prof_path;

/* One translation of a block (a block translated again gets another record). */
typedef struct tb_rec {
	uint64_t vaddr, execs;
	size_t insns;
} tb_rec;
static tb_rec **recs;
static size_t nrecs, caprecs;

static void on_mark(unsigned int vcpu, void *udata)
{
	(void)vcpu;
	(void)udata;
	if (nmarks < MAX_MARKS) marks[nmarks++] = count;
	else lost_marks++;
}

static void on_translate(qemu_plugin_id_t id, struct qemu_plugin_tb *tb)
{
	size_t i, n = qemu_plugin_tb_n_insns(tb);
	(void)id;
	if (prof_path) {
		tb_rec *r = calloc(1, sizeof *r);
		if (r && nrecs == caprecs) {
			size_t c = caprecs ? 2 * caprecs : 4096;
			tb_rec **nr = realloc(recs, c * sizeof *nr);
			if (nr) { recs = nr; caprecs = c; }
		}
		if (r && nrecs < caprecs) {
			r->vaddr = qemu_plugin_tb_vaddr(tb);
			r->insns = n;
			recs[nrecs++] = r;
			qemu_plugin_register_vcpu_tb_exec_inline(tb, QEMU_PLUGIN_INLINE_ADD_U64, &r->execs, 1);
		} else {
			free(r);
		}
	}
	for (i = 0; i < n; i++) {
		struct qemu_plugin_insn *insn = qemu_plugin_tb_get_insn(tb, i);
		/* the mark callback first: a mark records the instructions before it */
		if (have_mark && qemu_plugin_insn_vaddr(insn) == mark_addr)
			qemu_plugin_register_vcpu_insn_exec_cb(insn, on_mark, QEMU_PLUGIN_CB_NO_REGS, 0);
		qemu_plugin_register_vcpu_insn_exec_inline(insn, QEMU_PLUGIN_INLINE_ADD_U64, &count, 1);
	}
}

static void report(qemu_plugin_id_t id, void *udata)
{
	char line[64];
	unsigned i;
	FILE *f = out_path ? fopen(out_path, "w") : 0;
	(void)id;
	(void)udata;
	snprintf(line, sizeof line, "total %" PRIu64 "\n", count);
	if (f) fputs(line, f); else qemu_plugin_outs(line);
	for (i = 0; i < nmarks; i++) {
		snprintf(line, sizeof line, "mark %" PRIu64 "\n", marks[i]);
		if (f) fputs(line, f); else qemu_plugin_outs(line);
	}
	if (lost_marks) {
		snprintf(line, sizeof line, "lost_marks %u\n", lost_marks);
		if (f) fputs(line, f); else qemu_plugin_outs(line);
	}
	if (f) fclose(f);
	if (prof_path && (f = fopen(prof_path, "w")) != 0) {
		size_t k;
		for (k = 0; k < nrecs; k++)
			if (recs[k]->execs)
				fprintf(f, "%" PRIx64 " %zu %" PRIu64 "\n", recs[k]->vaddr, recs[k]->insns, recs[k]->execs);
		fclose(f);
	}
}

int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info, int argc, char **argv)
{
	int i;
	(void)info;
	for (i = 0; i < argc; i++) {
		if (!strncmp(argv[i], "mark=", 5)) {
			/* Thumb addresses carry bit 0 in symbol tables; instructions do not */
			mark_addr = strtoull(argv[i] + 5, 0, 0) & ~(uint64_t)1;
			have_mark = 1;
		} else if (!strncmp(argv[i], "prof=", 5)) {
			prof_path = argv[i] + 5;
		} else if (!strncmp(argv[i], "out=", 4)) {
			out_path = argv[i] + 4;
		} else {
			fprintf(stderr, "insn plugin: unknown argument %s\n", argv[i]);
			return -1;
		}
	}
	qemu_plugin_register_vcpu_tb_trans_cb(id, on_translate);
	qemu_plugin_register_atexit_cb(id, report, 0);
	return 0;
}

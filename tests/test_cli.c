/* plrender's command-line contract, run as a program: $PL_BIN/plrender (default
** build/bin), from the repository root. Outputs go to a temporary directory.
** The render checks need the core's methods; the option checks do not. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>
#include "pltest.h"
#include "patchline.h"
#include "patchline/file.h"

static char tmpdir[64];
static const char *bin;

static const char *tmp(const char *name)
{
	static char ring[8][512];
	static unsigned k;
	char *b = ring[k++ % 8];
	snprintf(b, sizeof ring[0], "%s/%s", tmpdir, name);
	return b;
}

static char *slurp(const char *path, size_t *len)
{
	FILE *f = fopen(path, "rb");
	char *b = NULL;
	size_t n = 0, cap = 0, got;
	if (!f)
		return NULL;
	do {
		if (n + 4096 > cap) {
			cap = cap ? 2 * cap : 65536;
			b = realloc(b, cap + 1);
		}
		got = fread(b + n, 1, cap - n, f);
		n += got;
	} while (got);
	fclose(f);
	b[n] = '\0';
	if (len)
		*len = n;
	return b;
}

/* What the last run() printed. */
static char *out_text, *err_text;

/* Runs plrender with `args` (a shell fragment; %T in it becomes the temporary
** directory). Returns the exit status, -1 if it did not exit normally. */
static int run(const char *args)
{
	char cmd[2048], a[1024];
	const char *p;
	size_t k = 0;
	int st;
	for (p = args; *p && k + 64 < sizeof a; p++) {
		if (p[0] == '%' && p[1] == 'T') {
			k += (size_t)snprintf(a + k, sizeof a - k, "%s", tmpdir);
			p++;
		} else {
			a[k++] = *p;
		}
	}
	a[k] = '\0';
	snprintf(cmd, sizeof cmd, "%s/plrender %s >%s/stdout.txt 2>%s/stderr.txt", bin, a, tmpdir,
	         tmpdir);
	st = system(cmd);
	free(out_text);
	free(err_text);
	out_text = slurp(tmp("stdout.txt"), NULL);
	err_text = slurp(tmp("stderr.txt"), NULL);
	if (!out_text)
		out_text = calloc(1, 1);
	if (!err_text)
		err_text = calloc(1, 1);
	return st != -1 && WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static int lines(const char *s)
{
	int n = 0;
	for (; *s; s++)
		n += *s == '\n';
	return n;
}

static int header_is(const char *path, const char *want)
{
	size_t len;
	char *b = slurp(path, &len);
	int ok = b && len >= strlen(want) && memcmp(b, want, strlen(want)) == 0;
	free(b);
	return ok;
}

static int read_pnm(const char *path, pl_file_image *img)
{
	pl_file_msg msg;
	int err = pl_file_read_pnm(path, img, &msg);
	if (err)
		printf("  (%s)\n", msg.text);
	return err;
}

/* Pixels where two id images differ (-1 if they cannot be compared). */
static long id_diff(const char *a, const char *b)
{
	pl_file_image x, y;
	long n = 0;
	size_t i;
	if (read_pnm(a, &x))
		return -1;
	if (read_pnm(b, &y)) {
		pl_file_image_free(&x);
		return -1;
	}
	if (x.w != y.w || x.h != y.h || x.channels != y.channels)
		n = -1;
	for (i = 0; n >= 0 && i < (size_t)x.w * (size_t)x.h * (size_t)x.channels; i++)
		n += x.v[i] != y.v[i];
	pl_file_image_free(&x);
	pl_file_image_free(&y);
	return n;
}

/* ---- the contract ---- */

static void test_contract(void)
{
	pl_file_image id, nrm;
	size_t i;
	long covered = 0, units = 0, facing = 0, bg_black = 1, in_range = 1;
	int rc = run("teapot --size 64x48 --id-out %T/a.pgm --normal-out %T/n.ppm -o %T/o.ppm");
	CHECK_MSG(rc == 0, "exit %d: %s", rc, err_text);
	CHECK_MSG(err_text[0] == '\0', "stderr: %s", err_text);
	CHECK(header_is(tmp("a.pgm"), "P5\n64 48\n65535\n"));
	CHECK(header_is(tmp("n.ppm"), "P6\n64 48\n65535\n"));
	CHECK(header_is(tmp("o.ppm"), "P6\n64 48\n255\n"));
	if (rc != 0 || read_pnm(tmp("a.pgm"), &id))
		return;
	if (read_pnm(tmp("n.ppm"), &nrm)) {
		pl_file_image_free(&id);
		return;
	}
	CHECK(id.w == 64 && id.h == 48 && nrm.channels == 3);
	for (i = 0; i < 64 * 48; i++) {
		const uint16_t *c = nrm.v + 3 * i;
		in_range &= id.v[i] <= 32;
		if (!id.v[i]) {
			bg_black &= c[0] == 0 && c[1] == 0 && c[2] == 0;
			continue;
		}
		covered++;
		{
			double x = c[0] / 65535.0 * 2 - 1, y = c[1] / 65535.0 * 2 - 1, z = c[2] / 65535.0 * 2 - 1;
			units += fabs(sqrt(x * x + y * y + z * z) - 1) < 0.01;
			facing += z > -0.05;   /* turned towards the viewer (+z in eye space) */
		}
	}
	CHECK(in_range);
	CHECK(bg_black);
	CHECK_MSG(covered > 64 * 48 / 10, "only %ld pixels covered", covered);
	CHECK(id.v[0] == 0 && id.v[64 * 48 - 1] == 0);   /* corners are background */
	CHECK_MSG(units >= covered * 99 / 100, "%ld of %ld normals are unit", units, covered);
	CHECK_MSG(facing >= covered * 99 / 100, "%ld of %ld normals face the viewer", facing, covered);
	pl_file_image_free(&id);
	pl_file_image_free(&nrm);
}

static void test_stats(void)
{
	pl_file_image id;
	long nz = 0;
	size_t i;
	const char *c;
	int rc = run("--size 64x48 --stats --repeat 2 --id-out %T/s.pgm");
	CHECK_MSG(rc == 0, "exit %d: %s", rc, err_text);
	CHECK_MSG(lines(err_text) == 1, "stderr: %s", err_text);
	CHECK(strncmp(err_text, "algo=", 5) == 0);
	CHECK(strstr(err_text, " covered=") && strstr(err_text, " arena_peak=") &&
	      strstr(err_text, " framebuffer=") && strstr(err_text, " lines=48"));
	c = strstr(err_text, " covered=");
	if (rc == 0 && c && read_pnm(tmp("s.pgm"), &id) == 0) {
		for (i = 0; i < (size_t)id.w * (size_t)id.h; i++)
			nz += id.v[i] != 0;
		CHECK_MSG(atol(c + 9) == nz, "covered=%ld, %ld ids", atol(c + 9), nz);
		pl_file_image_free(&id);
	}
}

static void test_builtin_is_file(void)
{
	int rc = run("--size 80x60 --id-out %T/b1.pgm");
	CHECK_EQ(rc, 0);
	rc = run("tests/data/teapot.bpt --size 80x60 --id-out %T/b2.pgm");
	CHECK_EQ(rc, 0);
	CHECK_EQ(id_diff(tmp("b1.pgm"), tmp("b2.pgm")), 0);
}

static void test_cpt_same_ids(void)
{
	pl_file_scene fs;
	pl_file_msg msg;
	const char *p = "tests/data/teapot.bpt";
	long d;
	int rc;
	CHECK(pl_file_load(&fs, &p, 1, &msg) == 0);
	CHECK(pl_file_write_cpt(tmp("teapot.cpt"), fs.wpatch, fs.nwpatch, &msg) == 0);
	pl_file_scene_free(&fs);
	/* the foundation's methods; a scan-line method may break a tie between two
	** patches the other way when a control point moved by its 1-LSB rounding */
	rc = run("%T/teapot.cpt --algo zbuffer --size 96x72 --id-out %T/c1.pgm");
	CHECK_MSG(rc == 0, "%s", err_text);
	rc = run("tests/data/teapot.bpt --algo zbuffer --size 96x72 --id-out %T/c2.pgm");
	CHECK_EQ(rc, 0);
	d = id_diff(tmp("c1.pgm"), tmp("c2.pgm"));
	CHECK_MSG(d == 0, "the .cpt teapot differs in %ld pixels (zbuffer)", d);
	rc = run("%T/teapot.cpt --algo catmull --size 96x72 --id-out %T/c1.pgm");
	CHECK_MSG(rc == 0, "%s", err_text);
	rc = run("tests/data/teapot.bpt --algo catmull --size 96x72 --id-out %T/c2.pgm");
	CHECK_EQ(rc, 0);
	d = id_diff(tmp("c1.pgm"), tmp("c2.pgm"));
	CHECK_MSG(d == 0, "the .cpt teapot differs in %ld pixels (catmull)", d);
}

/* The teapot in millimetres far from the origin looks the same as in metres,
** with the default camera and with one given in world units. */
static void test_world_units(void)
{
	FILE *in = fopen("tests/data/teapot.bpt", "r"), *out = fopen(tmp("mm.bpt"), "w");
	char line[256];
	long d;
	int rc;
	CHECK(in && out);
	if (!in || !out)
		return;
	while (fgets(line, sizeof line, in)) {
		double x, y, z;
		if (sscanf(line, "%lf %lf %lf", &x, &y, &z) == 3)
			fprintf(out, "%.17g %.17g %.17g\n", x * 1000 + 1e5, y * 1000 - 2e4, z * 1000 + 3e4);
		else
			fputs(line, out);
	}
	fclose(in);
	fclose(out);
	rc = run("%T/mm.bpt --size 96x72 --id-out %T/w1.pgm");
	CHECK_MSG(rc == 0, "%s", err_text);
	rc = run("tests/data/teapot.bpt --size 96x72 --id-out %T/w2.pgm");
	CHECK_EQ(rc, 0);
	d = id_diff(tmp("w1.pgm"), tmp("w2.pgm"));
	CHECK_MSG(d >= 0 && d <= 10, "the millimetre teapot differs in %ld pixels", d);
	rc = run("%T/mm.bpt --size 96x72 --eye 106000,-26000,37000 --at 100000,-20000,31500 "
	         "--light 1,-1,3 --id-out %T/w3.pgm");
	CHECK_MSG(rc == 0, "%s", err_text);
	rc = run("tests/data/teapot.bpt --size 96x72 --eye 6,-6,7 --at 0,0,1.5 --light 1,-1,3 "
	         "--id-out %T/w4.pgm");
	CHECK_EQ(rc, 0);
	d = id_diff(tmp("w3.pgm"), tmp("w4.pgm"));
	CHECK_MSG(d >= 0 && d <= 10, "the millimetre teapot with a camera differs in %ld pixels", d);
}

static void test_scenes(void)
{
	pl_file_image id;
	size_t i;
	unsigned max = 0, seen = 0;
	int rc = run("tests/data/cube.obj --eye 3,-4,2.5 --size 64x48 --id-out %T/cube.pgm -o %T/cube.png");
	CHECK_MSG(rc == 0, "%s", err_text);
	CHECK(header_is(tmp("cube.png"), "\x89PNG\r\n\x1a\n"));
	if (rc == 0 && read_pnm(tmp("cube.pgm"), &id) == 0) {
		for (i = 0; i < (size_t)id.w * (size_t)id.h; i++) {
			max = id.v[i] > max ? id.v[i] : max;
			seen |= 1u << (id.v[i] & 15);
		}
		CHECK(max <= 7);
		/* from (3, -4, 2.5): top (2), front (3) and right (4) */
		CHECK_MSG((seen & 0x1C) == 0x1C, "ids seen 0x%x", seen);
		pl_file_image_free(&id);
	}
	rc = run("teapot tests/data/cube.obj tests/data/tiny.cpt --size 64x48 --id-out %T/m.pgm");
	CHECK_MSG(rc == 0, "%s", err_text);
	if (rc == 0 && read_pnm(tmp("m.pgm"), &id) == 0) {
		for (max = 0, i = 0; i < (size_t)id.w * (size_t)id.h; i++)
			max = id.v[i] > max ? id.v[i] : max;
		CHECK(max <= 32 + 7 + 1);
		pl_file_image_free(&id);
	}
	/* a warning is one line and not an error */
	rc = run("tests/data/bad/mtl_unknown.obj --size 32x24");
	CHECK_EQ(rc, 0);
	CHECK(lines(err_text) == 1 && strstr(err_text, "warning") && strstr(err_text, "mtl_unknown.obj:5:"));
}

static void test_variants(void)
{
	long d;
	int rc;
	/* interlaced emission writes the same frame */
	rc = run("--size 64x48 -o %T/r.ppm");
	CHECK_EQ(rc, 0);
	rc = run("--size 64x48 --order interlaced -o %T/i.ppm");
	CHECK_EQ(rc, 0);
	rc = run("--size 64x48 --order=interlaced-bottom --repeat 2 -o %T/ib.ppm");
	CHECK_EQ(rc, 0);
	{
		size_t a, b, c;
		char *x = slurp(tmp("r.ppm"), &a), *y = slurp(tmp("i.ppm"), &b), *z = slurp(tmp("ib.ppm"), &c);
		CHECK(x && y && z && a == b && a == c && memcmp(x, y, a) == 0 && memcmp(x, z, a) == 0);
		free(x);
		free(y);
		free(z);
	}
	/* low-bit formats still write 8-bit RGB */
	rc = run("--size 33x21 --format rgb565 --dither diffuse -o %T/f.ppm");
	CHECK_EQ(rc, 0);
	CHECK(header_is(tmp("f.ppm"), "P6\n33 21\n255\n"));
	rc = run("--size 33x21 --format mono1 -o %T/f.png");
	CHECK_EQ(rc, 0);
	rc = run("--size 64x48 --algo zbuffer --shade flat --dice 4 --id-out %T/z.pgm");
	CHECK_MSG(rc == 0, "%s", err_text);
	rc = run("--size 64x48 --algo catmull --id-out %T/cm.pgm");
	CHECK_MSG(rc == 0, "%s", err_text);
	d = id_diff(tmp("z.pgm"), tmp("cm.pgm"));
	CHECK_MSG(d >= 0 && d < 64 * 48 / 10, "zbuffer and catmull differ in %ld pixels", d);
	rc = run("--size 16x12 --material 1,0,0,0.5,50 --ambient 0 --light 0,-1,0 --point-light 1,-5,3 "
	         "--eye 0,-10,2 --at 0,0,1 --up 0,0,1 --fov 40 --no-progress -o %T/l.ppm");
	CHECK_MSG(rc == 0, "%s", err_text);
}

/* examples/plrender/teapot_bpt.c is what gen_teapot.sh makes of tests/data/teapot.bpt. */
static void test_builtin_fresh(void)
{
	int st = system("sh examples/plrender/gen_teapot.sh | cmp -s - examples/plrender/teapot_bpt.c");
	CHECK_MSG(st == 0, "examples/plrender/teapot_bpt.c is stale: run "
	          "sh examples/plrender/gen_teapot.sh > examples/plrender/teapot_bpt.c");
}

static void test_progress(void)
{
	const char *last;
	int rc = run("--size 32x24 --progress --stats");
	CHECK_EQ(rc, 0);
	CHECK(strchr(err_text, '\r') != NULL && strstr(err_text, "100%") != NULL);
	last = strrchr(err_text, '\r');
	CHECK(last && strstr(last, "algo=") != NULL && lines(err_text) == 1);
	rc = run("--size 32x24 --no-progress");
	CHECK(rc == 0 && err_text[0] == '\0');
}

static void test_help_version(void)
{
	char want[64];
	const pl_method *m;
	unsigned i;
	int rc = run("--help");
	CHECK_EQ(rc, 0);
	CHECK(strstr(out_text, "usage: plrender") != NULL);
	CHECK(strstr(out_text, "--id-out") && strstr(out_text, "--normal-out") && strstr(out_text, "--stats"));
	for (i = 0; (m = pl_method_at(i)) != NULL; i++)
		CHECK_MSG(strstr(out_text, pl_method_name(m)) != NULL, "--help lacks %s", pl_method_name(m));
	CHECK(err_text[0] == '\0');
	rc = run("--version");
	CHECK_EQ(rc, 0);
	snprintf(want, sizeof want, "plrender %s\n", PL_VERSION);
	CHECK(strcmp(out_text, want) == 0);
}

/* ---- bad command lines: non-zero exit, exactly one line on stderr ---- */

typedef struct bad_cli {
	const char *args;
	const char *says;    /* a piece of the message */
} bad_cli;

static const bad_cli bad_clis[] = {
	{ "--size 0x48", "zero-size" },
	{ "--size 64x0", "zero-size" },
	{ "--size 64", "WxH" },
	{ "--size 99999x10", "too large" },
	{ "--size", "needs an argument" },
	{ "--bogus", "unknown option '--bogus'" },
	{ "-x", "unknown option '-x'" },
	{ "--eye 1,2", "X,Y,Z" },
	{ "--eye 1,2,zz", "X,Y,Z" },
	{ "--eye 1,1,1 --at 1,1,1", NULL },   /* PL_ERR_GEOM from the core */
	{ "--eye 0,0,9 --at 0,0,0", NULL },   /* view direction parallel to up */
	{ "--eye 1e12,0,0", "too far" },
	{ "--up 0,0,0", "zero" },
	{ "--fov 0", "(0, 180)" },
	{ "--fov 200", "(0, 180)" },
	{ "--fov abc", "bad number" },
	{ "--algo nope", "unknown method 'nope'" },
	{ "--format rgb999", "unknown pixel format" },
	{ "--shade shiny", "unknown value 'shiny'" },
	{ "--order sideways", "unknown value" },
	{ "--dither maybe", "unknown value" },
	{ "--dice 0", "out of range" },
	{ "--dice 2.5", "whole number" },
	{ "--repeat 0", "out of range" },
	{ "--ambient 1.5", "[0, 1]" },
	{ "--material 2,0,0,0,1", "[0, 1]" },
	{ "--material 1,1,1,1", "R,G,B,KS,N" },
	{ "--light 0,0,0", "zero" },
	{ "--light 1,0,0 --light 1,0,0 --light 1,0,0 --light 1,0,0 --light 1,0,0 --light 1,0,0 "
	  "--light 1,0,0 --light 1,0,0 --light 1,0,0", "too many lights" },
	{ "--stats=yes", "takes no argument" },
	{ "-o %T/x.gif", ".png or .ppm" },
	{ "-o %T/no/such/dir/x.ppm", "no/such/dir/x.ppm" },
	{ "--id-out %T/no/such/dir/x.pgm", "x.pgm" },
	{ "tests/data/bad/nan.bpt", "nan.bpt:6:" },
	{ "tests/data/bad/index_high.obj", "index_high.obj:4:" },
	{ "tests/data/bad/truncated.bpt", "truncated.bpt:10:" },
	{ "tests/data/bad/mtl_bad.obj", "kd_word.mtl:3:" },
	{ "tests/data/no_such.bpt", "no_such.bpt" },
	{ "tests/data/bad/unknown.xyz", "unknown.xyz" },
	{ "tests/data/bad/ratio.bpt", "ratio.bpt: " },
	{ "teapot tests/data/bad/ratio.bpt", "teapot: " },   /* the teapot is lost next to it */
};

static void test_bad_options(void)
{
	char geom[128];
	size_t i;
	snprintf(geom, sizeof geom, "%s", pl_err_str(PL_ERR_GEOM));
	for (i = 0; i < sizeof bad_clis / sizeof bad_clis[0]; i++) {
		const bad_cli *b = &bad_clis[i];
		char args[1024];
		int rc;
		snprintf(args, sizeof args, "%s --size 32x24", b->args);
		if (strncmp(b->args, "--size", 6) == 0)
			snprintf(args, sizeof args, "%s", b->args);
		rc = run(args);
		CHECK_MSG(rc > 0, "'%s': exit %d", b->args, rc);
		CHECK_MSG(lines(err_text) == 1 && strncmp(err_text, "plrender: ", 10) == 0,
		          "'%s': stderr '%s'", b->args, err_text);
		CHECK_MSG(strstr(err_text, b->says ? b->says : geom) != NULL, "'%s': '%s' lacks '%s'",
		          b->args, err_text, b->says ? b->says : geom);
		CHECK_MSG(out_text[0] == '\0', "'%s': stdout '%s'", b->args, out_text);
	}
}

/* --port with a device that is not there: exit 1, one line naming the spec and
** the device, nothing written (not even -o). The devices themselves are tested
** against the kernel's drivers by make vm-test. */
static void test_port_errors(void)
{
	static const struct { const char *spec, *says; } cases[] = {
		{ "fbdev:%T/nofb", "nofb: No such file" },
		{ "fbdev:/dev/null", "FBIOGET_VSCREENINFO" },
		{ "v4l2:%T/nodev", "nodev: No such file" },
		{ "spi:st7789,dev=%T/nospi,dc=0", "nospi: No such file" },
		{ "spi:st7789,dev=%T/nospi", "dc=LINE is required" },
		{ "fbdev,rotate=45x", "rotate=DEG" },
		{ "v4l2:%T/nodev:sideways", "unknown field order" },
		{ "gud:12345", "VID:PID" },
		{ "nonsense", "unknown port" },
	};
	size_t i;
	for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		char args[512];
		int rc;
		remove(tmp("p.ppm"));
		snprintf(args, sizeof args, "teapot --size 32x24 --port %s -o %%T/p.ppm", cases[i].spec);
		rc = run(args);
		CHECK_MSG(rc == 1, "--port %s: exit %d", cases[i].spec, rc);
		CHECK_MSG(lines(err_text) == 1 && strncmp(err_text, "plrender: --port ", 17) == 0 &&
		          strstr(err_text, cases[i].says) && strstr(err_text + 17, "--port") == NULL,
		          "--port %s: stderr '%s' (wants one line with '%s')", cases[i].spec, err_text, cases[i].says);
		CHECK_MSG(access(tmp("p.ppm"), F_OK) != 0, "--port %s: -o written after the port failed", cases[i].spec);
	}
}

static void cleanup(void)
{
	static const char *const names[] = {
		"stdout.txt", "stderr.txt", "a.pgm", "n.ppm", "o.ppm", "s.pgm", "b1.pgm", "b2.pgm",
		"teapot.cpt", "c1.pgm", "c2.pgm", "mm.bpt", "w1.pgm", "w2.pgm", "w3.pgm", "w4.pgm",
		"cube.pgm", "cube.png", "m.pgm", "r.ppm", "i.ppm", "ib.ppm", "f.ppm", "f.png", "z.pgm",
		"cm.pgm", "l.ppm", "x.gif", "p.ppm"
	};
	size_t i;
	for (i = 0; i < sizeof names / sizeof names[0]; i++)
		remove(tmp(names[i]));
	rmdir(tmpdir);
}

int main(void)
{
	static char path[512];
	const char *dir = getenv("PL_BIN");
	snprintf(path, sizeof path, "%s", dir && *dir ? dir : "build/bin");
	bin = path;
	snprintf(tmpdir, sizeof tmpdir, "/tmp/pl_test_cli.XXXXXX");
	if (!mkdtemp(tmpdir)) {
		printf("cannot make a temporary directory\n");
		return 1;
	}
	{
		char exe[600];
		snprintf(exe, sizeof exe, "%s/plrender", bin);
		if (access(exe, X_OK) != 0) {
			printf("FAIL: %s is not there (build it, or set PL_BIN)\n", exe);
			pl_test_fail++;
			rmdir(tmpdir);
			return pl_test_report();
		}
	}
	RUN(test_help_version);
	RUN(test_builtin_fresh);
	RUN(test_progress);
	RUN(test_bad_options);
	RUN(test_port_errors);
	RUN(test_contract);
	RUN(test_stats);
	RUN(test_builtin_is_file);
	RUN(test_cpt_same_ids);
	RUN(test_world_units);
	RUN(test_scenes);
	RUN(test_variants);
	cleanup();
	free(out_text);
	free(err_text);
	return pl_test_report();
}

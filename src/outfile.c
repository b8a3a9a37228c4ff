/* outfile.c: temporary file, fsync, rename (see outfile.h). */
#include "outfile.h"

#include "err.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* a temporary name stays within NAME_MAX (255) whatever the target's */
#define TMP_BASE_MAX 200

static int
fail(struct outfile *o, int e, const char *what)
{
	return err_fail(FAUST_EXIT_IO, "cannot write %s: %s%s", o->path, what, strerror(e ? e : EIO));
}

int
outfile_open(struct outfile *o, const char *path)
{
	static unsigned serial;
	o->fp = NULL;
	o->tmp[0] = '\0';
	size_t n = strlen(path);
	if (n == 0 || n >= sizeof(o->path) - TMP_BASE_MAX / 4 || path[n - 1] == '/')
		return err_fail(FAUST_EXIT_IO, "cannot write '%s': not a file name that fits %d bytes", path,
				OUTFILE_PATH_MAX - TMP_BASE_MAX / 4);
	memcpy(o->path, path, n + 1);
	struct stat sb;
	if (lstat(path, &sb) == 0 && S_ISLNK(sb.st_mode)) {
		/* replace the file the link names, and keep the link */
		char real[PATH_MAX];
		if (realpath(path, real) && strlen(real) < sizeof(o->path) - TMP_BASE_MAX / 4)
			snprintf(o->path, sizeof(o->path), "%s", real);
	}
	if (stat(o->path, &sb) == 0 && S_ISDIR(sb.st_mode))
		return fail(o, EISDIR, "");
	if (stat(o->path, &sb) == 0 && !S_ISREG(sb.st_mode)) {
		/* a device or a pipe (/dev/stdout): nothing to rename over, write it */
		o->fp = fopen(o->path, "wb");
		return o->fp ? 0 : fail(o, errno, "");
	}
	path = o->path;
	const char *slash = strrchr(path, '/');
	int dir_len = slash ? (int)(slash - path) + 1 : 0;
	const char *base = path + dir_len;
	for (int tries = 0; tries < 100; tries++) {
		int len = snprintf(o->tmp, sizeof(o->tmp), "%.*s.%.*s.%ld.%u.tmp", dir_len, path, TMP_BASE_MAX, base,
				   (long)getpid(), serial++);
		if (len < 0 || (size_t)len >= sizeof(o->tmp))
			break;
		int fd = open(o->tmp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
		if (fd < 0 && errno == EEXIST)
			continue;
		if (fd < 0) {
			int e = errno;
			o->tmp[0] = '\0';
			return fail(o, e, "");
		}
		o->fp = fdopen(fd, "wb");
		if (!o->fp) {
			int e = errno;
			close(fd);
			unlink(o->tmp);
			o->tmp[0] = '\0';
			return fail(o, e, "");
		}
		return 0;
	}
	o->tmp[0] = '\0';
	return fail(o, EEXIST, "no free temporary name: ");
}

void
outfile_discard(struct outfile *o)
{
	if (o->fp)
		fclose(o->fp);
	o->fp = NULL;
	if (o->tmp[0])
		unlink(o->tmp);
	o->tmp[0] = '\0';
}

/* the rename is durable once the directory entry is on disk too */
static int
sync_dir(const struct outfile *o)
{
	char dir[OUTFILE_PATH_MAX];
	const char *slash = strrchr(o->path, '/');
	if (!slash)
		snprintf(dir, sizeof(dir), ".");
	else
		snprintf(dir, sizeof(dir), "%.*s", slash == o->path ? 1 : (int)(slash - o->path), o->path);
	int fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
	if (fd < 0)
		return errno;
	/* some file systems cannot sync a directory: nothing more to do there */
	int e = fsync(fd) != 0 && errno != EINVAL && errno != EROFS ? errno : 0;
	close(fd);
	return e;
}

int
outfile_open_in(struct outfile *o, const char *dir, const char *name)
{
	char path[OUTFILE_PATH_MAX];
	snprintf(path, sizeof(path), "%s/%s", dir, name);
	return outfile_open(o, path);
}

int
outfile_commit(struct outfile *o)
{
	if (!o->fp)
		return fail(o, EBADF, "not open: ");
	int e = 0;
	const char *what = "";
	if (fflush(o->fp) != 0 || ferror(o->fp)) {
		e = errno;
		what = "";
	} else if (fsync(fileno(o->fp)) != 0 && (o->tmp[0] || errno != EINVAL)) {
		e = errno;
		what = "fsync: ";
	}
	if (fclose(o->fp) != 0 && !e) {
		e = errno;
		what = "";
	}
	o->fp = NULL;
	if (!o->tmp[0]) /* a device or pipe, written in place */
		return e ? fail(o, e, what) : 0;
	if (!e && rename(o->tmp, o->path) != 0) {
		e = errno;
		what = "rename: ";
	}
	if (e) {
		unlink(o->tmp);
		o->tmp[0] = '\0';
		return fail(o, e, what);
	}
	o->tmp[0] = '\0';
	if ((e = sync_dir(o)) != 0)
		return fail(o, e, "written, but its directory could not be synced: ");
	return 0;
}

int
outfile_finish(struct outfile *o, int status)
{
	if (status != 0) {
		outfile_discard(o);
		return status;
	}
	return outfile_commit(o);
}

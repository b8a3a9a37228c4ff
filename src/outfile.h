/* outfile.h: every file faust writes, written atomically.
 *
 * outfile_open() creates a temporary file next to the target (same
 * directory, so the rename stays on one file system), named
 * ".<name>.<pid>.<n>.tmp"; the caller writes through o->fp; outfile_commit()
 * flushes, checks every write, fsyncs, renames it over the target and
 * fsyncs the directory, the way git and SQLite do. Until the rename the
 * target is untouched, so a full disk, a failed write or a stop leaves the
 * old file (or none) and never a truncated one; any failure, and
 * outfile_discard(), removes the temporary file.
 * A symbolic link keeps pointing where it did (the file it names is
 * replaced); a target that is a device or a pipe (/dev/stdout, /dev/null)
 * is written in place, there being nothing to rename over.
 * Does not: lock the target (a concurrent writer's rename wins), keep the
 * old file's owner or mode (new files get 0666 less the umask), or buffer
 * in its own memory (stdio's buffer, as for fopen).
 * Errors: FAUST_EXIT_IO with one line "cannot write PATH: why".
 */
#ifndef FAUST_OUTFILE_H
#define FAUST_OUTFILE_H

#include <stdio.h>

#define OUTFILE_PATH_MAX 1024

struct outfile {
	FILE *fp;                    /* write here; NULL when not open */
	char path[OUTFILE_PATH_MAX]; /* the target */
	char tmp[OUTFILE_PATH_MAX];  /* the temporary file */
};

/* Creates the temporary file for path; o->fp is open for writing. */
int outfile_open(struct outfile *o, const char *path);
/* The same for dir/name (a command's files in its --out folder). */
int outfile_open_in(struct outfile *o, const char *dir, const char *name);
/* Makes the written bytes the target's content, or (any failure) leaves the
 * target as it was. The temporary file is gone either way. */
int outfile_commit(struct outfile *o);
/* Drops what was written; the target is untouched. Safe on a closed o. */
void outfile_discard(struct outfile *o);
/* outfile_commit() when status is 0, else outfile_discard(); returns the
 * first failure (status, or the commit's). */
int outfile_finish(struct outfile *o, int status);

#endif

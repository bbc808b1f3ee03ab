"""A study shared by workers on many machines (docs/tuning.md): two scripts/tune.py worker
processes on one PostgreSQL study (Optuna's RDB storage), against a real local server that
this test starts on a private port and data dir (Debian's ``postgresql`` package: initdb and
pg_ctl, as the ``postgres`` user when run as root). Skipped, with the reason, where no
server can be started."""
import glob
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time

import pytest

from paths import REPO

optuna = pytest.importorskip("optuna")
psycopg2 = pytest.importorskip("psycopg2")

TUNE = os.path.join(REPO, "scripts", "tune.py")


def driver_url(url: str) -> str:
    """What tune.py makes of a plain postgresql:// URL: the psycopg2 driver."""
    return url.replace("postgresql://", "postgresql+psycopg2://", 1)


def _pg_bin():
    for name in ("initdb", "pg_ctl"):
        if shutil.which(name) is None:
            found = sorted(glob.glob(f"/usr/lib/postgresql/*/bin/{name}"))
            if not found:
                return None
    found = sorted(glob.glob("/usr/lib/postgresql/*/bin/initdb"))
    return os.path.dirname(found[-1]) if found else os.path.dirname(shutil.which("initdb"))


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def postgres_url():
    bindir = _pg_bin()
    if bindir is None:
        pytest.skip("PostgreSQL is not installed (Debian: apt-get install postgresql; "
                    "scripts/bootstrap.sh installs it)")
    as_user = []
    if os.geteuid() == 0:
        if shutil.which("runuser") is None:
            pytest.skip("running as root without runuser: cannot start PostgreSQL as a user")
        try:
            import pwd
            pwd.getpwnam("postgres")
        except KeyError:
            pytest.skip("running as root and there is no 'postgres' user to start the server as")
        as_user = ["runuser", "-u", "postgres", "--"]
    base = tempfile.mkdtemp(prefix="tune_pg_")
    data = os.path.join(base, "data")
    if as_user:
        shutil.chown(base, "postgres")
        os.chmod(base, 0o755)
    port = _free_port()
    log = os.path.join(base, "server.log")

    def run(*cmd, timeout=120):
        return subprocess.run(as_user + list(cmd), capture_output=True, text=True,
                              timeout=timeout)

    init = run(os.path.join(bindir, "initdb"), "-D", data, "-U", "postgres", "--auth=trust",
               "-E", "UTF8")
    if init.returncode != 0:
        shutil.rmtree(base, ignore_errors=True)
        pytest.skip(f"initdb failed: {init.stderr.strip()[-300:]}")
    start = run(os.path.join(bindir, "pg_ctl"), "-D", data, "-l", log, "-w", "-t", "60",
                "-o", f"-p {port} -k {base} -c listen_addresses=127.0.0.1", "start")
    if start.returncode != 0:
        text = open(log).read()[-300:] if os.path.exists(log) else start.stderr[-300:]
        shutil.rmtree(base, ignore_errors=True)
        pytest.skip(f"PostgreSQL did not start: {text.strip()}")
    try:
        conn = psycopg2.connect(host="127.0.0.1", port=port, user="postgres", dbname="postgres")
        conn.autocommit = True
        conn.cursor().execute("CREATE DATABASE tune")
        conn.close()
        yield f"postgresql://postgres@127.0.0.1:{port}/tune"
    finally:
        run(os.path.join(bindir, "pg_ctl"), "-D", data, "-m", "fast", "-w", "stop")
        shutil.rmtree(base, ignore_errors=True)


def test_two_workers_add_trials_to_one_study(postgres_url, tmp_path):
    """Two tune.py processes (two 'machines'), the same --storage and --study: one study
    holds both workers' trials, the baseline once, and a third call reports on them all."""
    common = ["--storage", postgres_url, "--study", "shared", "--starts", "cone_too_close",
              "--parking", "0", "--trials", "3"]
    # the first worker creates the study (and its baseline) before the second joins
    first = subprocess.Popen([sys.executable, TUNE, *common, "--out", str(tmp_path / "a")],
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                             cwd=REPO)
    deadline = time.time() + 120
    while time.time() < deadline:
        try:
            if optuna.get_all_study_names(driver_url(postgres_url)):
                break
        except Exception:   # the schema is being created
            pass
        time.sleep(0.5)
    second = subprocess.Popen([sys.executable, TUNE, *common, "--seed", "7",
                               "--out", str(tmp_path / "b")],
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                              cwd=REPO)
    outs = [p.communicate(timeout=600)[0] for p in (first, second)]
    assert first.returncode == 0 and second.returncode == 0, "\n".join(o[-2000:] for o in outs)
    study = optuna.load_study(study_name="shared", storage=driver_url(postgres_url))
    complete = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    assert len(complete) == 6
    workers = {t.user_attrs["worker"].split(":")[1].split("/")[0] for t in complete}
    assert workers == {str(first.pid), str(second.pid)}
    assert sum(bool(t.user_attrs.get("baseline")) for t in study.trials) == 1
    report = subprocess.run([sys.executable, TUNE, *common[:-1], "0", "--out",
                             str(tmp_path / "r")], capture_output=True, text=True, cwd=REPO,
                            timeout=300)
    assert report.returncode == 0, report.stderr[-2000:]
    assert "6 complete" in report.stdout
    assert (tmp_path / "r" / "shared" / "best_parking.yaml").is_file()
    assert (tmp_path / "r" / "shared" / "pareto.png").is_file()
    summary = (tmp_path / "r" / "shared" / "summary.json").read_text()
    assert "postgresql://postgres" in summary

"""Timeline of one ``mis-theory lqg`` run with the figure workers (issue 12), on stderr.

    .venv/bin/python docs/handoff/issue-12-figure-workers-timeline.py [extra lqg flags]

Wraps FigureWorkers and LQGFigures with time stamps (main process and workers).
"""
import time, sys, os, tempfile
T0 = time.perf_counter()
def stamp(msg): print(f"[{time.perf_counter()-T0:6.3f}] {msg}", file=sys.stderr)
from mis_theory.cli import main
import mis_theory.cli._figure_workers as FW
import mis_theory.experiments._lqg_figures as LF
stamp("cli imported")
orig_start = FW.FigureWorkers.start.__func__
def start(cls, *a, **k):
    stamp("fork"); p = orig_start(cls, *a, **k); stamp(f"forked {len(p.workers)} workers: {[w.names for w in p.workers]}"); return p
FW.FigureWorkers.start = classmethod(start)
orig_finish = FW.FigureWorkers.finish
def finish(self, job):
    stamp("finish: job sent"); r = orig_finish(self, job); stamp(f"finish done, failures {list(self.failures)}"); return r
FW.FigureWorkers.finish = finish
orig_ctx = FW.FigureWorkers.send_context
def ctx(self, c):
    stamp("context"); orig_ctx(self, c)
FW.FigureWorkers.send_context = ctx
# worker-side stamps
ow = LF.LQGFigures.warm
def warm(self): stamp(f"  w{os.getpid()} warm start"); ow(self); stamp(f"  w{os.getpid()} warm done")
LF.LQGFigures.warm = warm
op = LF.LQGFigures.prepare
def prep(self, n, c): stamp(f"  w{os.getpid()} prepare"); op(self, n, c); stamp(f"  w{os.getpid()} prepared")
LF.LQGFigures.prepare = prep
od = LF.LQGFigures.draw
def draw(self, n, j): stamp(f"  w{os.getpid()} draw {n}"); r = od(self, n, j); stamp(f"  w{os.getpid()} drew {n}"); return r
LF.LQGFigures.draw = draw
import mis_theory.experiments as E, mis_theory.cli.lqg as CL, mis_theory.experiments.runner as R
ore = E.run_experiment
def re(*a, **k): stamp("run_experiment start"); r = ore(*a, **k); stamp("run_experiment done"); return r
E.run_experiment = re
obp = R.build_problem
def bp(c): stamp("build_problem"); r = obp(c); stamp("built"); return r
R.build_problem = bp
owp = CL.write_paper_measure
def wp(*a): stamp("paper start"); r = owp(*a); stamp("paper done"); return r
CL.write_paper_measure = wp
rc = main(["lqg", "--agents", "optimist", "--runs", "1", "--horizon", "5000", "--quiet", "--out", tempfile.mkdtemp()] + sys.argv[1:])
stamp(f"main returned {rc}")

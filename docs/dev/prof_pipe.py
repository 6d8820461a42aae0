import cProfile, pstats, time, sys
sys.path.insert(0, '.')
from rotor_twin.config import load_scenario
from rotor_twin.simulation import Simulation
from rotor_twin.streams import StreamEncoder
from rotor_twin.pipeline import DiagnosticsPipeline
from rotor_twin_msgs_py.blocks import SignalBlock, decode_scenario
sc = load_scenario('config/default.yaml')
sim = Simulation(sc); enc = StreamEncoder(sc, sim)
sim.settle()
blocks=[]
T=40.0
n=int(T*sim.fs)//sim.block_samples
for _ in range(n):
    b=sim.next_block(sim.block_samples)
    blocks.append(SignalBlock(t=b.t, y=b.y, names=enc.names, units=enc.units, dt=sim.dt))
def run(pr=None):
    pipe = DiagnosticsPipeline(sc.diagnostics, decode_scenario(enc.scenario_msg().data))
    nu=0
    t0=time.process_time()
    if pr: pr.enable()
    for b in blocks: nu+=len(list(pipe.feed(b)))
    if pr: pr.disable()
    return time.process_time()-t0, nu
run()
c,nu=run(); print(f'warm: {c:.2f} s CPU for {T} sim s = {T/c:.1f} sim s per CPU s, {nu} updates, {c/nu*1e3:.1f} ms/update')
pr=cProfile.Profile(); run(pr)
pstats.Stats(pr).sort_stats('tottime').print_stats(25)
pstats.Stats(pr).sort_stats('cumulative').print_stats(30)

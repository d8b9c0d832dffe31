"""Generating a dataset, outermost first (each module calls the next):

1. ``job``: a render job (``simgen render``): the output folder and its job.json, which shards are missing,
   local worker processes, a cluster slice (``--shard i/N``) or Ray, the manifest at the end;
2. ``shard``: one shard, stateless: (scenario config, seed, shard index) -> shards/<shard>.h5;
3. ``plan``: one episode's plan, deterministic in (seed, shard, episode): bodies, motions, cameras, the world
   (one planner per scenario kind);
4. ``episode``: a plan rendered and labelled frame by frame into the shard.
"""

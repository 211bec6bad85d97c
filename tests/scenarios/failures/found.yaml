# the post-mortem classes found on 2000 varied tuning arenas (10000-11999), each with a case here
classes:
- gave up
- 'home short: lost after'
- 'home short: not found'
- 'home short: not taken in'
- red collected
- red touched
- time limit
- wall hit

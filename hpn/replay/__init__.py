"""Replays: recorded frames drawn with matplotlib, as pictures, GIF or MP4 movies and inline HTML, per kitchen."""

<?xml version="1.0" encoding="utf-8"?>
<rhubarbResult>
  <metadata>
    <soundFile>/home/anna/takes/hello.wav</soundFile>
    <duration>0.95</duration>
  </metadata>
  <mouthCues>
    <mouthCue start="0.00" end="0.10">X</mouthCue>
    <mouthCue start="0.10" end="0.18">C</mouthCue>
    <mouthCue start="0.18" end="0.24">B</mouthCue>
    <mouthCue start="0.24" end="0.31">H</mouthCue>
    <mouthCue start="0.31" end="0.45">E</mouthCue>
    <mouthCue start="0.45" end="0.52">F</mouthCue>
    <mouthCue start="0.52" end="0.63">E</mouthCue>
    <mouthCue start="0.63" end="0.70">H</mouthCue>
    <mouthCue start="0.70" end="0.78">B</mouthCue>
    <mouthCue start="0.78" end="0.95">X</mouthCue>
  </mouthCues>
</rhubarbResult>

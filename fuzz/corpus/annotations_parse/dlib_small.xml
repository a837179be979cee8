<images>
<image file='a.jpg'>
<box top='10' left='20' width='30' height='40'>
<part name='36' x='25' y='20'/>
<part name='99' x='1' y='2'/>
</box>
</image>
</images>
